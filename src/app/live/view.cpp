// The live view (view.h): a loop that reads keys, plays the lesson, advances the session to the
// next redraw and draws the frame and the three lines under it.
#include "app/live/view.h"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "app/live/interpreter.h"
#include "app/live/rate_meter.h"
#include "core/text.h"
#include "core/world.h"
#ifdef SALTATION_HAVE_RENDER
#include "render/png_io.h"
#endif

namespace saltation::live {

namespace {

constexpr int kStatusLines = 3;  // status, keys, message/caption
constexpr int kSupersample = 2;  // half-block frames: rendered 2x, averaged

#ifdef SALTATION_HAVE_RENDER
/// Averages factor x factor blocks (RGB; alpha 255).
std::vector<std::uint8_t> downsample(const std::vector<std::uint8_t>& rgba, int width, int height,
                                     int factor) {
  const int w = width / factor, h = height / factor;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h * 4, 255);
  const int n = factor * factor;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k) {
        int sum = 0;
        for (int dy = 0; dy < factor; ++dy)
          for (int dx = 0; dx < factor; ++dx)
            sum +=
                rgba[(static_cast<std::size_t>(y * factor + dy) * width + (x * factor + dx)) * 4 +
                     k];
        out[(static_cast<std::size_t>(y) * w + x) * 4 + k] =
            static_cast<std::uint8_t>((sum + n / 2) / n);
      }
  return out;
}

std::vector<std::uint8_t> png_bytes(const std::vector<std::uint8_t>& rgba, int width, int height) {
  try {
    const std::string png = render::encode_png(rgba.data(), width, height);
    return {png.begin(), png.end()};
  } catch (const std::exception&) {
    return {};  // no image this frame; the view goes on
  }
}
#endif

struct Layout {
  int cols = 0, rows = 0, frame_rows = 0;
  bool too_small = true;
};

Layout layout_for(const term::Size& size) {
  Layout l;
  l.cols = size.cols;
  l.rows = size.rows;
  l.frame_rows = size.rows - kStatusLines;
  l.too_small = size.cols < kMinCols || size.rows < kMinRows;
  return l;
}

}  // namespace

/// color_locked: the live view's state of key k, shown in its help (none in --help).
std::vector<std::string> help_lines(double frame_dt, std::optional<bool> color_locked) {
  return {
      "saltation live: keys",
      "",
      "+ = Up          wind up   (Shields number + " + format("%.3f", kShieldsStep) + ")",
      "- _ Down        wind down (Shields number - " + format("%.3f", kShieldsStep) + ")",
      "p               perturb the bed now",
      "l               lift on/off (c_l 0 <-> " + format("%.3f", kLiftOn) + ")",
      "f               grain-stress feedback on/off",
      "b               periodic perturbation on/off (c 0 <-> " + format("%.1f", kPerturbOn) + ")",
      "space           pause / resume",
      "n               one frame interval (1/render.fps = " + format("%.3g", frame_dt) +
          " s) while paused",
      "c               colour by: speed, vx, vy, height",
      std::string("k               colour range: locked (one for the run) / per frame") +
          (!color_locked   ? ""
           : *color_locked ? "; now locked"
                           : "; now per frame"),
      "o               overlays: none, wind, wind+h0, conc., momentum, all",
      "z Z 0           zoom in, zoom out, whole domain",
      "Left Right [ ]  pan sideways (zoomed in)",
      "PgUp PgDn { }   pan up and down (zoomed in)",
      "r               record on/off (each to DIR/recording_N/: frames, movie)",
      "s               snapshot PNG (DIR)",
      "? Esc           this help",
      "q Ctrl-C        quit (writes summary.json, timeseries.csv, ...)",
  };
}

namespace {

class LiveView {
 public:
  LiveView(Session& s, double redraw, term::Display display, std::vector<ScriptCommand> lesson)
      : s_(s), redraw_(redraw), display_(display), lesson_(std::move(lesson)) {}

  /// Runs until q, a signal or a closed terminal.
  EndReason run(int in_fd, int out_fd) {
    in_fd_ = in_fd;
    out_fd_ = out_fd;
    term::RawMode raw(in_fd, out_fd);
    resize();
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / redraw_));
    auto next_draw = Clock::now();
    rate_.restart(s_.now(), s_.world().steps());
    EndReason reason = EndReason::kQuit;
    for (;;) {
      if (const int sig = term::pending_signal()) {
        reason = end_by_signal(sig);
        break;
      }
      if (hangup_) {
        reason = EndReason::kHangup;
        break;
      }
      read_keys();
      if (quit_) break;
      if (term::take_resize()) resize();
      next_draw += period;
      const auto now = Clock::now();
      if (next_draw < now) next_draw = now;  // behind: no catching up
      if (!paused_) {
        step_lesson();
        if (quit_) break;
        const double target = run_until_ ? *run_until_ : std::numeric_limits<double>::infinity();
        if (s_.advance(target, next_draw) && run_until_) run_until_.reset();
      } else {
        wait_input(next_draw);
      }
      update_rate();
      draw();
    }
    if (display_ == term::Display::kKitty) term::write_all(out_fd_, term::kitty_clear());
    raw.restore();
    return reason;
  }

 private:
  void step_lesson() {
    while (!run_until_ && next_command_ < lesson_.size() && !quit_) {
      const ScriptCommand& c = lesson_[next_command_++];
      if (c.name == "run") {
        run_until_ = s_.now() + run_seconds(c);
        lesson_status_ = "lesson line " + std::to_string(c.line) + ": run " + c.args[0] + " s";
      } else if (!execute(s_, c)) {
        quit_ = true;
      }
    }
    if (!run_until_ && next_command_ >= lesson_.size()) lesson_status_.clear();
  }

  void wait_input(Clock::time_point until) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) return;
    pollfd p{in_fd_, POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }

  void read_keys() {
    char buf[256];
    for (;;) {
      pollfd p{in_fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) break;
      if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
        hangup_ = true;
        return;
      }
      const ssize_t n = ::read(in_fd_, buf, sizeof buf);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN) break;
        hangup_ = true;
        return;
      }
      if (n == 0) break;
      decoder_.feed(buf, static_cast<std::size_t>(n));
      last_input_ = Clock::now();
    }
    if (Clock::now() - last_input_ > std::chrono::milliseconds(30)) decoder_.flush();
    while (auto key = decoder_.next()) on_key(*key);
  }

  double aspect() const {
    return layout_.cols > 0 ? (2.0 * layout_.frame_rows) / layout_.cols : 0.5;
  }

  void on_key(const term::Key& k) {
    using term::KeyCode;
    const char32_t c = k.code == KeyCode::kChar ? k.ch : 0;
    if (help_ && (k.code == KeyCode::kEscape || c == '?')) {
      help_ = false;
      return;
    }
    if (c == 'q' || c == 3 /* Ctrl-C */) {
      quit_ = true;
    } else if (c == '+' || c == '=' || k.code == KeyCode::kUp) {
      s_.set_shields(s_.world().theta() + kShieldsStep, "key");
    } else if (c == '-' || c == '_' || k.code == KeyCode::kDown) {
      s_.set_shields(s_.world().theta() - kShieldsStep, "key");
    } else if (c == 'p') {
      s_.perturb(std::nullopt);
    } else if (c == 'l') {
      s_.toggle_lift();
    } else if (c == 'f') {
      s_.toggle_feedback();
    } else if (c == 'b') {
      s_.toggle_perturbation();
    } else if (c == ' ') {
      paused_ = !paused_;
      s_.log(paused_ ? "pause" : "resume");
      s_.message(paused_ ? "paused (space resumes, n steps one frame)" : "running");
      rate_.restart(s_.now(), s_.world().steps());
    } else if (c == 'n') {
      if (!paused_) {
        paused_ = true;
        s_.message("paused");
      } else {
        s_.advance(s_.now() + s_.frame_dt());
        s_.log("step one frame");
        s_.message("one frame: t = " + format("%.3f", s_.now()) + " s");
      }
    } else if (c == 'c') {
      s_.cycle_color();
    } else if (c == 'o') {
      s_.cycle_overlays();
    } else if (c == 'k') {
      s_.toggle_color_lock();
    } else if (c == 'z') {
      s_.zoom(1.5, aspect());
    } else if (c == 'Z') {
      s_.zoom(1 / 1.5, aspect());
    } else if (c == '0') {
      s_.reset_view();
    } else if (c == '[' || k.code == KeyCode::kLeft) {
      s_.pan(-1, 0, aspect());
    } else if (c == ']' || k.code == KeyCode::kRight) {
      s_.pan(1, 0, aspect());
    } else if (c == '{' || k.code == KeyCode::kPageUp) {
      s_.pan(0, 1, aspect());
    } else if (c == '}' || k.code == KeyCode::kPageDown) {
      s_.pan(0, -1, aspect());
    } else if (c == 'r') {
      s_.set_recording(!s_.recording());
    } else if (c == 's') {
      try {
        s_.write_snapshot("");
      } catch (const std::exception& e) {
        s_.message(std::string("snapshot failed: ") + e.what());
      }
    } else if (c == '?') {
      help_ = true;
    } else if (k.code == KeyCode::kEscape) {
      // nothing open
    } else if (c >= 32 && c < 127) {
      s_.message(std::string("key '") + static_cast<char>(c) + "' does nothing; ? shows the keys");
    }
  }

  void resize() {
    const auto size = term::terminal_size(out_fd_).value_or(
        term::terminal_size(in_fd_).value_or(term::Size{80, 24, 0, 0}));
    size_ = size;
    layout_ = layout_for(size);
    term::write_all(out_fd_, std::string(term::kReset) + std::string(term::kClearScreen));
    if (display_ == term::Display::kKitty) term::write_all(out_fd_, term::kitty_clear());
  }

  void update_rate() {
    if (!paused_) rate_.update(s_.now(), s_.world().steps());
  }

  std::string status_line() const {
    std::string line =
        "t " + format("%.3f", s_.now()) + " s  theta " + format("%.4f", s_.world().theta()) +
        "  u* " + format("%.3f", s_.world().u_star()) + " m/s  q~ " + format("%.4f", s_.q_tilde()) +
        "  air " + std::to_string(s_.world().airborne()) + "  [" + s_.effects_text() + "]  ";
    if (paused_)
      line += "PAUSED";
    else
      line +=
          rate_.rate() >= 0 ? format("%.3g", rate_.rate()) + " sim-s/s" : std::string("- sim-s/s");
    line += s_.color_locked() ? "  range locked" : "  range per frame";
    if (s_.recording())
      line += "  REC #" + std::to_string(s_.recording_number()) + " " +
              std::to_string(s_.frames_recorded());
    return line;
  }

  void draw() {
    if (hangup_) return;
    std::string out(term::kSyncBegin);
    if (layout_.too_small) {
      out +=
          term::move_to(1) + std::string(term::kReset) + std::string(term::kClearLine) +
          term::fit("terminal too small (" + std::to_string(layout_.cols) + "x" +
                        std::to_string(layout_.rows) + "): enlarge to " + std::to_string(kMinCols) +
                        "x" + std::to_string(kMinRows) + " or press q",
                    layout_.cols);
      out += term::kSyncEnd;
      if (!term::write_all(out_fd_, out)) hangup_ = true;
      return;
    }
    const int cols = layout_.cols, frame_rows = layout_.frame_rows;
#ifdef SALTATION_HAVE_RENDER
    if (help_) {
      const auto lines = help_lines(s_.frame_dt(), s_.color_locked());
      int width = 0;
      for (const auto& l : lines) width = std::max(width, term::display_width(l));
      width = std::min(width + 4, cols);
      const int left = std::max(1, (cols - width) / 2 + 1);
      if (display_ == term::Display::kKitty) out += term::kitty_clear();
      out += std::string(term::kReset);
      for (int r = 0; r < frame_rows; ++r) {
        out += term::move_to(r + 1) + std::string(term::kClearLine);
        const int k = r - 1;
        if (k >= 0 && k < static_cast<int>(lines.size())) {
          out += term::move_to(r + 1, left) + "  " +
                 term::fit(lines[static_cast<std::size_t>(k)], width - 2);
        }
      }
    } else {
      const Snapshot snap = s_.snapshot();
      if (display_ == term::Display::kKitty) {
        int cw = size_.pixel_width > 0 ? size_.pixel_width / std::max(1, size_.cols) : 8;
        int ch = size_.pixel_height > 0 ? size_.pixel_height / std::max(1, size_.rows) : 16;
        cw = std::max(cw, 1);
        ch = std::max(ch, 1);
        int w = cols * cw, h = frame_rows * ch;
        if (w > 1600) {
          h = h * 1600 / w;
          w = 1600;
        }
        const auto& rgba = s_.draw_sized(snap, w, h);
        out += term::kitty_image(png_bytes(rgba, w, h), cols, frame_rows);
      } else {
        const int w = cols * kSupersample, h = 2 * frame_rows * kSupersample;
        const auto small = downsample(s_.draw_sized(snap, w, h), w, h, kSupersample);
        out += term::half_blocks(small.data(), cols, 2 * frame_rows, 1);
      }
    }
#else
    out += term::move_to(1) + "built without the renderer: no frames";
#endif
    std::string third = s_.current_message();
    if (third.empty()) third = s_.caption().empty() ? lesson_status_ : "\u00bb " + s_.caption();
    if (third.empty() && !lesson_status_.empty()) third = lesson_status_;
    const std::string keys =
        "q quit  ? help  +/- wind  p perturb  l lift  f feedback  b periodic  space pause  n step  "
        "c colour  k range lock  o overlays  z/Z zoom  [ ] pan  r record  s snapshot";
    out += std::string(term::kReset);
    out += term::move_to(frame_rows + 1) + "\x1b[1m" + term::fit(status_line(), cols) +
           std::string(term::kReset) + std::string(term::kClearLine);
    out += term::move_to(frame_rows + 2) + "\x1b[2m" + term::fit(keys, cols) +
           std::string(term::kReset) + std::string(term::kClearLine);
    out += term::move_to(frame_rows + 3) + term::fit(third, cols) + std::string(term::kClearLine);
    out += term::kSyncEnd;
    if (!term::write_all(out_fd_, out)) hangup_ = true;
  }

  Session& s_;
  double redraw_;
  term::Display display_;
  std::vector<ScriptCommand> lesson_;
  std::size_t next_command_ = 0;
  std::optional<double> run_until_;
  std::string lesson_status_;
  int in_fd_ = 0, out_fd_ = 1;
  term::Size size_;
  Layout layout_;
  term::KeyDecoder decoder_;
  Clock::time_point last_input_{};
  bool quit_ = false, paused_ = false, help_ = false, hangup_ = false;
  RateMeter rate_;
};

}  // namespace

EndReason run_view(Session& s, double redraw, term::Display display,
                   std::vector<ScriptCommand> lesson, int in_fd, int out_fd) {
  LiveView view(s, redraw, display, std::move(lesson));
  return view.run(in_fd, out_fd);
}

}  // namespace saltation::live
