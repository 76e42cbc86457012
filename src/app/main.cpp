// saltation: command-line entry point (placeholder while the core is built).
int main() { return 0; }
