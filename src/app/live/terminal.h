// The terminal side of `saltation live`: raw mode (termios) that is restored on every way out,
// signals turned into flags for the session loop, key decoding (arrows and other escape
// sequences), and frames drawn as true-colour half blocks (any terminal, tmux) or sent as an
// inline PNG through the kitty graphics protocol.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace saltation::term {

// ---- Signals -------------------------------------------------------------------------------

/// SIGINT, SIGTERM and SIGHUP (unless ignored from the start, as under nohup) set a flag (the
/// session ends cleanly and writes its outputs);
/// SIGWINCH sets a resize flag; SIGPIPE is ignored (a closed terminal shows up as a failed write);
/// a crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) restores the terminal before it kills us.
void install_signal_handlers();
/// The signal that asked the session to end (0 when none has).
int pending_signal();
/// True once after each SIGWINCH.
bool take_resize();
/// Name of a signal for messages ("SIGHUP", ...).
std::string signal_name(int signal);

// ---- Raw mode ------------------------------------------------------------------------------

struct Size {
  int cols = 0, rows = 0;  // character cells
  int pixel_width = 0,
      pixel_height = 0;  // of the whole text area, 0 when the terminal does not say
};
/// The size of the terminal on fd, if it is one.
std::optional<Size> terminal_size(int fd);

/// Raw input (no echo, no line buffering, no signal keys: Ctrl-C arrives as a key), the
/// alternate screen and a hidden cursor while it lives. The previous state comes back on
/// destruction, at exit() and after a fatal error (std::terminate), whichever comes first.
class RawMode {
 public:
  /// Throws std::runtime_error when in_fd is not a terminal.
  RawMode(int in_fd, int out_fd);
  ~RawMode();
  RawMode(const RawMode&) = delete;
  RawMode& operator=(const RawMode&) = delete;
  /// Restores the terminal now (idempotent).
  void restore();
};

// ---- Keys ----------------------------------------------------------------------------------

enum class KeyCode {
  kChar,  // a printable character (or a control character) in `ch`
  kUp,
  kDown,
  kLeft,
  kRight,
  kPageUp,
  kPageDown,
  kHome,
  kEnd,
  kEscape,
  kEnter,
  kBackspace,
  kTab,
};

struct Key {
  KeyCode code = KeyCode::kChar;
  char32_t ch = 0;  // for kChar
};

/// Turns the bytes a terminal sends into keys: UTF-8 characters, CSI and SS3 sequences
/// (ESC [ A, ESC O A, ESC [ 5 ~, with or without modifiers); unknown sequences are dropped.
class KeyDecoder {
 public:
  void feed(const char* data, std::size_t n);
  /// The next complete key, if any. A lone ESC stays pending until flush() (call it when no
  /// more bytes have come for a moment: then it is the Esc key).
  std::optional<Key> next();
  /// Declares the input idle: a pending lone ESC becomes kEscape.
  void flush();

 private:
  std::string buffer_;
  bool idle_ = false;
};

// ---- Output --------------------------------------------------------------------------------

enum class Display { kBlocks, kKitty };
/// kKitty when TERM is xterm-kitty or KITTY_WINDOW_ID is set, and we are not inside tmux or
/// screen (which would swallow the graphics); kBlocks otherwise.
Display detect_display();

/// A frame as half blocks: each character cell is "▀" with the upper pixel as foreground and the
/// lower one as background (24-bit colour). rgba is width x height (height even), top row
/// first; the frame's first row goes to terminal row `top_row` (1-based), column 1.
std::string half_blocks(const std::uint8_t* rgba, int width, int height, int top_row);

/// A PNG shown at the top left through the kitty graphics protocol over cols x rows cells
/// (base64, in 4096-byte chunks; image id 1, replaced by the next frame; the cursor stays).
std::string kitty_image(const std::vector<std::uint8_t>& png, int cols, int rows);
/// Removes the images kitty_image placed.
std::string kitty_clear();

std::string base64(const std::uint8_t* data, std::size_t n);

/// Writes everything (retrying on EINTR and partial writes); false when the terminal is gone.
bool write_all(int fd, std::string_view text);

/// Cursor to row, column (1-based), then clear to the end of the line.
std::string move_to(int row, int col = 1);
inline constexpr std::string_view kClearLine = "\x1b[K";
inline constexpr std::string_view kReset = "\x1b[0m";
inline constexpr std::string_view kClearScreen = "\x1b[2J";
inline constexpr std::string_view kSyncBegin =
    "\x1b[?2026h";  // synchronised update (ignored where unknown)
inline constexpr std::string_view kSyncEnd = "\x1b[?2026l";

/// Display width of UTF-8 text (one column per code point: enough for the text the session shows).
int display_width(std::string_view utf8);
/// Cuts UTF-8 text to at most `cols` display columns.
std::string fit(std::string_view utf8, int cols);

}  // namespace saltation::term
