#include "app/live/terminal.h"

#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace saltation::term {

// ---- Signals -------------------------------------------------------------------------------

namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_resize = 0;

// The terminal state to come back to; the signal handler may use it (tcsetattr and write are
// async-signal-safe), so it lives in plain statics.
struct SavedTerminal {
  volatile std::sig_atomic_t active = 0;
  int in_fd = -1, out_fd = -1;
  termios state{};
};
SavedTerminal g_saved;
constexpr char kLeave[] = "\x1b[0m\x1b[?25h\x1b[?1049l";

void restore_saved() {
  if (!g_saved.active) return;
  g_saved.active = 0;
  ssize_t ignored = ::write(g_saved.out_fd, kLeave, sizeof kLeave - 1);
  (void)ignored;
  ::tcsetattr(g_saved.in_fd, TCSANOW, &g_saved.state);
}

extern "C" void on_end_signal(int signal) {
  if (g_signal != 0) {
    // A second request while the session is ending: leave at once.
    restore_saved();
    ::_exit(128 + signal);
  }
  g_signal = signal;
}

extern "C" void on_resize(int) {
  g_resize = 1;
}

// A crash: give the terminal back, then die of the same signal (SA_RESETHAND restored the default).
extern "C" void on_crash(int signal) {
  restore_saved();
  ::raise(signal);
}

std::terminate_handler g_previous_terminate = nullptr;
[[noreturn]] void on_terminate() {
  restore_saved();
  if (g_previous_terminate) g_previous_terminate();
  std::abort();
}

void at_exit_restore() {
  restore_saved();
}

}  // namespace

void install_signal_handlers() {
  struct sigaction end {};
  end.sa_handler = on_end_signal;
  sigemptyset(&end.sa_mask);
  end.sa_flags =
      0;  // no SA_RESTART: a blocking poll or read returns, and the loop looks at the flag
  for (int s : {SIGINT, SIGTERM}) sigaction(s, &end, nullptr);
  // A hang-up ignored from the start (nohup: a sweep meant to outlive its terminal) stays
  // ignored.
  struct sigaction hup {};
  if (sigaction(SIGHUP, nullptr, &hup) != 0 || hup.sa_handler != SIG_IGN)
    sigaction(SIGHUP, &end, nullptr);
  struct sigaction winch {};
  winch.sa_handler = on_resize;
  sigemptyset(&winch.sa_mask);
  winch.sa_flags = SA_RESTART;
  sigaction(SIGWINCH, &winch, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  struct sigaction crash {};
  crash.sa_handler = on_crash;
  sigemptyset(&crash.sa_mask);
  crash.sa_flags = SA_RESETHAND;
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(s, &crash, nullptr);
}

int pending_signal() {
  return g_signal;
}

bool take_resize() {
  if (!g_resize) return false;
  g_resize = 0;
  return true;
}

std::string signal_name(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "signal " + std::to_string(signal);
  }
}

// ---- Raw mode ------------------------------------------------------------------------------

std::optional<Size> terminal_size(int fd) {
  winsize ws{};
  if (::ioctl(fd, TIOCGWINSZ, &ws) != 0 || ws.ws_col == 0 || ws.ws_row == 0) return std::nullopt;
  return Size{ws.ws_col, ws.ws_row, ws.ws_xpixel, ws.ws_ypixel};
}

RawMode::RawMode(int in_fd, int out_fd) {
  termios state{};
  if (!::isatty(in_fd) || ::tcgetattr(in_fd, &state) != 0)
    throw std::runtime_error("the input is not a terminal");
  g_saved.in_fd = in_fd;
  g_saved.out_fd = out_fd;
  g_saved.state = state;
  static bool hooks = false;
  if (!hooks) {
    hooks = true;
    std::atexit(at_exit_restore);
    g_previous_terminate = std::set_terminate(on_terminate);
  }
  termios raw = state;
  raw.c_iflag &= ~static_cast<tcflag_t>(BRKINT | ICRNL | INPCK | ISTRIP | IXON);
  raw.c_lflag &= ~static_cast<tcflag_t>(ECHO | ICANON | ISIG | IEXTEN);
  raw.c_cflag |= CS8;
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  if (::tcsetattr(in_fd, TCSANOW, &raw) != 0)
    throw std::runtime_error(std::string("cannot set the terminal to raw mode: ") +
                             std::strerror(errno));
  g_saved.active = 1;
  write_all(out_fd, "\x1b[?1049h\x1b[?25l\x1b[2J");
}

RawMode::~RawMode() {
  restore();
}

void RawMode::restore() {
  restore_saved();
}

// ---- Keys ----------------------------------------------------------------------------------

namespace {

// The cursor keys' final byte, the same after CSI (ESC [) and SS3 (ESC O).
std::optional<Key> cursor_key(char final_byte) {
  switch (final_byte) {
    case 'A':
      return Key{KeyCode::kUp, 0};
    case 'B':
      return Key{KeyCode::kDown, 0};
    case 'C':
      return Key{KeyCode::kRight, 0};
    case 'D':
      return Key{KeyCode::kLeft, 0};
    case 'H':
      return Key{KeyCode::kHome, 0};
    case 'F':
      return Key{KeyCode::kEnd, 0};
    default:
      return std::nullopt;
  }
}

}  // namespace

void KeyDecoder::feed(const char* data, std::size_t n) {
  buffer_.append(data, n);
  idle_ = false;
}

void KeyDecoder::flush() {
  idle_ = true;
}

std::optional<Key> KeyDecoder::next() {
  while (!buffer_.empty()) {
    const auto b = static_cast<unsigned char>(buffer_[0]);
    if (b == 0x1b) {
      if (buffer_.size() == 1) {
        if (!idle_) return std::nullopt;
        buffer_.clear();
        return Key{KeyCode::kEscape, 0};
      }
      const char kind = buffer_[1];
      if (kind == '[') {
        // CSI: parameters 0x30-0x3f, intermediates 0x20-0x2f, one final byte 0x40-0x7e.
        std::size_t i = 2;
        while (i < buffer_.size() && static_cast<unsigned char>(buffer_[i]) >= 0x20 &&
               static_cast<unsigned char>(buffer_[i]) <= 0x3f)
          ++i;
        if (i >= buffer_.size()) {
          if (!idle_) return std::nullopt;
          buffer_.clear();  // a broken sequence
          return std::nullopt;
        }
        const char final_byte = buffer_[i];
        const std::string params = buffer_.substr(2, i - 2);
        buffer_.erase(0, i + 1);
        const int first = std::atoi(params.c_str());
        if (const std::optional<Key> key = cursor_key(final_byte)) return key;
        if (final_byte == '~') {
          if (first == 5) return Key{KeyCode::kPageUp, 0};
          if (first == 6) return Key{KeyCode::kPageDown, 0};
          if (first == 1 || first == 7) return Key{KeyCode::kHome, 0};
          if (first == 4 || first == 8) return Key{KeyCode::kEnd, 0};
        }
        continue;  // focus, mouse, F-keys...: not ours
      }
      if (kind == 'O') {
        if (buffer_.size() < 3) {
          if (!idle_) return std::nullopt;
          buffer_.clear();
          return std::nullopt;
        }
        const char final_byte = buffer_[2];
        buffer_.erase(0, 3);
        if (const std::optional<Key> key = cursor_key(final_byte)) return key;
        continue;
      }
      // ESC and another key (Alt+key): the Esc key, then that key.
      buffer_.erase(0, 1);
      return Key{KeyCode::kEscape, 0};
    }
    if (b == '\r' || b == '\n') {
      buffer_.erase(0, 1);
      return Key{KeyCode::kEnter, 0};
    }
    if (b == 0x7f || b == 0x08) {
      buffer_.erase(0, 1);
      return Key{KeyCode::kBackspace, 0};
    }
    if (b == '\t') {
      buffer_.erase(0, 1);
      return Key{KeyCode::kTab, 0};
    }
    if (b < 0x80) {
      buffer_.erase(0, 1);
      return Key{KeyCode::kChar, b};
    }
    // UTF-8.
    const std::size_t len = b >= 0xf0 ? 4 : b >= 0xe0 ? 3 : b >= 0xc0 ? 2 : 1;
    if (len == 1) {  // a stray continuation byte
      buffer_.erase(0, 1);
      continue;
    }
    if (buffer_.size() < len) {
      if (!idle_) return std::nullopt;
      buffer_.clear();
      return std::nullopt;
    }
    char32_t c = b & (0xff >> (len + 1));
    for (std::size_t k = 1; k < len; ++k)
      c = (c << 6) | (static_cast<unsigned char>(buffer_[k]) & 0x3f);
    buffer_.erase(0, len);
    return Key{KeyCode::kChar, c};
  }
  return std::nullopt;
}

// ---- Output --------------------------------------------------------------------------------

Display detect_display() {
  const char* tmux = std::getenv("TMUX");
  const char* term = std::getenv("TERM");
  const std::string t = term ? term : "";
  if ((tmux && *tmux) || t.rfind("screen", 0) == 0 || t.rfind("tmux", 0) == 0)
    return Display::kBlocks;
  if (t == "xterm-kitty") return Display::kKitty;
  if (const char* kitty = std::getenv("KITTY_WINDOW_ID"); kitty && *kitty) return Display::kKitty;
  return Display::kBlocks;
}

std::string move_to(int row, int col) {
  char s[32];
  std::snprintf(s, sizeof s, "\x1b[%d;%dH", row, col);
  return s;
}

std::string half_blocks(const std::uint8_t* rgba, int width, int height, int top_row) {
  std::string out;
  out.reserve(static_cast<std::size_t>(width) * static_cast<std::size_t>(height / 2) * 8 + 64);
  char sgr[48];
  for (int r = 0; r + 1 < height; r += 2) {
    out += move_to(top_row + r / 2);
    long fg = -1, bg = -1;  // colours in force on this row (none at its start)
    const std::uint8_t* up = rgba + static_cast<std::size_t>(r) * width * 4;
    const std::uint8_t* low = up + static_cast<std::size_t>(width) * 4;
    for (int x = 0; x < width; ++x) {
      const long f = (long{up[4 * x]} << 16) | (long{up[4 * x + 1]} << 8) | up[4 * x + 2];
      const long b = (long{low[4 * x]} << 16) | (long{low[4 * x + 1]} << 8) | low[4 * x + 2];
      if (f != fg) {
        std::snprintf(sgr, sizeof sgr, "\x1b[38;2;%ld;%ld;%ldm", f >> 16, (f >> 8) & 0xff,
                      f & 0xff);
        out += sgr;
        fg = f;
      }
      if (b != bg) {
        std::snprintf(sgr, sizeof sgr, "\x1b[48;2;%ld;%ld;%ldm", b >> 16, (b >> 8) & 0xff,
                      b & 0xff);
        out += sgr;
        bg = b;
      }
      out += "\u2580";
    }
    out += kReset;
  }
  return out;
}

std::string base64(const std::uint8_t* data, std::size_t n) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (unsigned{data[i]} << 16) | (unsigned{data[i + 1]} << 8) | data[i + 2];
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += kDigits[v & 63];
  }
  if (i < n) {
    const unsigned v = (unsigned{data[i]} << 16) | (i + 1 < n ? unsigned{data[i + 1]} << 8 : 0u);
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < n ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string kitty_image(const std::vector<std::uint8_t>& png, int cols, int rows) {
  const std::string payload = base64(png.data(), png.size());
  constexpr std::size_t kChunk = 4096;
  std::string out = move_to(1, 1);
  char head[96];
  std::snprintf(head, sizeof head, "\x1b_Ga=T,f=100,i=1,p=1,c=%d,r=%d,C=1,q=2,", cols, rows);
  for (std::size_t pos = 0; pos < payload.size() || pos == 0; pos += kChunk) {
    const bool last = pos + kChunk >= payload.size();
    out += pos == 0 ? std::string(head) : std::string("\x1b_G");
    out += last ? "m=0;" : "m=1;";
    out.append(payload, pos, kChunk);
    out += "\x1b\\";
    if (payload.empty()) break;
  }
  return out;
}

std::string kitty_clear() {
  return "\x1b_Ga=d,d=A,q=2\x1b\\";
}

bool write_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0) {
      if (errno == EINTR) {
        if (g_signal != 0) return false;
        continue;
      }
      if (errno == EAGAIN) {
        ::usleep(1000);
        continue;
      }
      return false;
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

int display_width(std::string_view utf8) {
  int w = 0;
  for (const char c : utf8) w += (static_cast<unsigned char>(c) & 0xc0) != 0x80;
  return w;
}

std::string fit(std::string_view utf8, int cols) {
  std::size_t end = 0;
  int w = 0;
  while (end < utf8.size()) {
    std::size_t len = 1;
    while (end + len < utf8.size() && (static_cast<unsigned char>(utf8[end + len]) & 0xc0) == 0x80)
      ++len;
    if (w + 1 > cols) break;
    ++w;
    end += len;
  }
  return std::string(utf8.substr(0, end));
}

}  // namespace saltation::term
