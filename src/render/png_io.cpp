#include "render/png_io.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>

#include "core/atomic_file.h"

namespace saltation::render {
namespace {

// The writer. Rendered frames are flat backgrounds and disks, antialiased edges, text and thin
// curves, for which zlib's general LZ77 search costs most of the time and finds little more: here
// the rows go unfiltered and each pixel is either its three bytes as literals or part of a run
// copied from the pixel before (distance 3) or from the row above (distance one row), whichever
// is longer. Each block of rows gets Huffman codes made from its own symbol counts, or is stored
// when that is smaller (noise).

constexpr int kMaxRun = 86;                   // pixels: deflate's longest match, 258 bytes
constexpr std::size_t kBlockBytes = 1 << 18;  // of stream per block: a code per image region
constexpr std::size_t kStoredMax = 65535;     // bytes of one stored block
constexpr std::size_t kWindow = 32768;        // deflate's farthest distance
constexpr int kLitLenSymbols = 286, kDistanceSymbols = 30, kCodeLengthSymbols = 19;
constexpr int kEndOfBlock = 256, kFirstLength = 257;
constexpr unsigned kMaxCodeLength = 15, kMaxCodeLengthLength = 7;
constexpr std::array<int, 29> kLengthBase = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                             15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                             67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<unsigned, 29> kLengthExtraBits = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                       2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr unsigned distance_extra_bits(int symbol) {
  return symbol < 4 ? 0 : static_cast<unsigned>(symbol / 2 - 1);
}
constexpr std::array<std::uint8_t, kCodeLengthSymbols> kCodeLengthOrder = {
    16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
constexpr std::array<unsigned, kCodeLengthSymbols> kRepeatBits = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                                                  0, 0, 0, 0, 0, 0, 2, 3, 7};

// Pixels load as little-endian words, red the low byte and alpha the high one, on any machine.
std::uint32_t load_le32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
  return v;
}
std::uint64_t load_le64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
  return v;
}
void store_le64(std::uint8_t* p, std::uint64_t v) {
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
  std::memcpy(p, &v, sizeof v);
}
void store_be32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

constexpr std::uint32_t kRgb = 0x00ffffff;  // of a pixel: alpha is not written

/// How many pixels from `a` on have the RGB of those from `b`, up to `most`.
int equal_pixels(const std::uint8_t* a, const std::uint8_t* b, int most) {
  const auto differ = [a, b](int n) {  // in pixels n and n + 1
    return (load_le64(a + 4 * n) ^ load_le64(b + 4 * n)) & (std::uint64_t{kRgb} << 32 | kRgb);
  };
  int n = 0;
  // Whole pixels first, alpha and all (a few vector instructions), then RGB alone.
  while (n + 8 <= most && std::memcmp(a + 4 * n, b + 4 * n, 32) == 0) n += 8;
  for (; n + 2 <= most; n += 2)
    if (const std::uint64_t d = differ(n)) return n + ((d & kRgb) ? 0 : 1);
  if (n < most && !((load_le32(a + 4 * n) ^ load_le32(b + 4 * n)) & kRgb)) ++n;
  return n;
}

/// Adler-32 continued over rows as the stream holds them: a filter byte 0, then RGB. Over a
/// stretch of n pixels, s2 gains 3n times s1 and each byte times the number of bytes from it to
/// the stretch's end; with t_i = r + g + b of pixel i, that is
///   3 (n sum t - sum i t) - sum (g + 2b),
/// plain sums, which vectorise, where zlib's adler32 would need the RGB bytes copied out first.
std::uint32_t adler32_rows(std::uint32_t adler, const std::uint8_t* rgba, int width, int rows) {
  constexpr std::uint64_t kBase = 65521;
  constexpr int kStretch = 2048;  // keeps sum i t below 2^32
  std::uint64_t s1 = adler & 0xffff, s2 = adler >> 16;
  for (int y = 0; y < rows; ++y) {
    s2 = (s2 + s1) % kBase;  // the filter byte
    for (int x0 = 0; x0 < width; x0 += kStretch) {
      const std::uint32_t n = static_cast<std::uint32_t>(std::min(kStretch, width - x0));
      const std::uint8_t* p = rgba + (static_cast<std::size_t>(y) * width + x0) * 4;
      std::uint32_t sum = 0, weighted = 0, tail = 0;
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t pixel = load_le32(p + 4 * i);
        const std::uint32_t g = pixel >> 8 & 0xff, b = pixel >> 16 & 0xff;
        const std::uint32_t t = (pixel & 0xff) + g + b;
        sum += t;
        weighted += i * t;
        tail += g + 2 * b;
      }
      s2 = (s2 + 3 * n * s1 + 3 * (std::uint64_t{n} * sum - weighted) - tail) % kBase;
      s1 = (s1 + sum) % kBase;
    }
  }
  return static_cast<std::uint32_t>(s2 << 16 | s1);
}

/// Deflate's bit order: codes fill each byte from its lowest bit. Up to 56 bits may be added
/// between flushes; a flush stores 8 bytes, so the output needs 8 bytes to spare.
class BitWriter {
 public:
  explicit BitWriter(std::uint8_t* out) : out_(out) {}
  void add(std::uint64_t bits, unsigned count) {
    buffer_ |= bits << count_;
    count_ += count;
  }
  void flush() {
    store_le64(out_, buffer_);
    out_ += count_ / 8;
    buffer_ >>= count_ & ~7u;
    count_ %= 8;
  }
  void put(std::uint64_t bits, unsigned count) {
    add(bits, count);
    flush();
  }
  /// Pads to a whole byte and returns where the next byte goes, for bytes written directly;
  /// `resume_at` continues after them.
  std::uint8_t* align() {
    flush();
    if (count_ > 0) ++out_;
    buffer_ = 0;
    count_ = 0;
    return out_;
  }
  void resume_at(std::uint8_t* out) { out_ = out; }

 private:
  std::uint8_t* out_;
  std::uint64_t buffer_ = 0;
  unsigned count_ = 0;
};

struct Code {
  std::uint64_t bits;  // in the order written
  unsigned length;
};

/// Lengths of an optimal prefix code for the counts with none longer than `max_length`:
/// Huffman's construction, on counts halved (every used symbol kept) until the code fits.
void code_lengths(const std::uint32_t* counts, int n, unsigned max_length, std::uint8_t* lengths) {
  std::array<std::uint32_t, kLitLenSymbols> weight_of{};
  std::copy(counts, counts + n, weight_of.begin());
  // A decoder wants at least two codes.
  for (int i = 0, used = static_cast<int>(n - std::count(counts, counts + n, 0u)); used < 2; ++i)
    if (weight_of[i] == 0) {
      weight_of[i] = 1;
      ++used;
    }
  for (;;) {
    // The leaves sorted by weight; the inner nodes come out in increasing weight too, so the
    // two lightest are at the heads of the two queues.
    std::array<std::uint64_t, kLitLenSymbols> leaves;
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (weight_of[i] > 0) leaves[m++] = std::uint64_t{weight_of[i]} << 16 | std::uint64_t(i);
    std::sort(leaves.begin(), leaves.begin() + m);
    std::array<std::uint64_t, 2 * kLitLenSymbols> weight;
    std::array<int, 2 * kLitLenSymbols> parent;
    for (int i = 0; i < m; ++i) weight[i] = leaves[i] >> 16;
    int leaf = 0, inner = m, made = m;
    const auto lightest = [&] {
      return leaf < m && (inner == made || weight[leaf] <= weight[inner]) ? leaf++ : inner++;
    };
    for (; made < 2 * m - 1; ++made) {
      const int a = lightest(), b = lightest();
      weight[made] = weight[a] + weight[b];
      parent[a] = parent[b] = made;
    }
    std::array<unsigned, 2 * kLitLenSymbols> depth;
    depth[made - 1] = 0;
    unsigned deepest = 0;
    for (int i = made - 2; i >= 0; --i) {
      depth[i] = depth[parent[i]] + 1;
      deepest = std::max(deepest, depth[i]);
    }
    if (deepest <= max_length) {
      std::fill(lengths, lengths + n, 0);
      for (int i = 0; i < m; ++i) lengths[leaves[i] & 0xffff] = static_cast<std::uint8_t>(depth[i]);
      return;
    }
    for (auto& w : weight_of) w = (w + 1) / 2;
  }
}

/// Deflate's canonical codes for these lengths, bit-reversed for BitWriter.
void canonical_codes(const std::uint8_t* lengths, int n, Code* codes) {
  std::array<unsigned, kMaxCodeLength + 1> count{}, next{};
  for (int i = 0; i < n; ++i) ++count[lengths[i]];
  count[0] = 0;
  for (unsigned length = 1; length <= kMaxCodeLength; ++length)
    next[length] = (next[length - 1] + count[length - 1]) << 1;
  for (int i = 0; i < n; ++i) {
    unsigned code = next[lengths[i]]++, reversed = 0;
    for (unsigned k = 0; k < lengths[i]; ++k, code >>= 1) reversed = reversed << 1 | (code & 1);
    codes[i] = {reversed, lengths[i]};
  }
}

/// A deflate symbol with its extra bits.
struct Symbol {
  int symbol;
  unsigned extra_bits;
  std::uint32_t extra;
};

/// The length symbol of each run of 1 to kMaxRun pixels.
constexpr std::array<Symbol, kMaxRun + 1> kRunLength = [] {
  std::array<Symbol, kMaxRun + 1> table{};
  for (int pixels = 1; pixels <= kMaxRun; ++pixels) {
    int s = static_cast<int>(kLengthBase.size()) - 1;
    while (kLengthBase[s] > 3 * pixels) --s;
    table[pixels] = {kFirstLength + s, kLengthExtraBits[s],
                     static_cast<std::uint32_t>(3 * pixels - kLengthBase[s])};
  }
  return table;
}();

Symbol distance_symbol(std::size_t distance) {
  std::size_t base = 1;
  for (int s = 0;; ++s) {
    const std::size_t span = std::size_t{1} << distance_extra_bits(s);
    if (distance < base + span)
      return {s, distance_extra_bits(s), static_cast<std::uint32_t>(distance - base)};
    base += span;
  }
}

/// The image, and the distances of runs in its stream of rows (a filter byte, then RGB).
struct Frame {
  Frame(const std::uint8_t* pixels, int w, int h)
      : rgba(pixels),
        width(w),
        height(h),
        row_bytes(static_cast<std::size_t>(w) * 4),
        stream_row(static_cast<std::size_t>(w) * 3 + 1),
        runs_from_above(stream_row <= kWindow),
        before(distance_symbol(3)),
        above(runs_from_above ? distance_symbol(stream_row) : Symbol{}) {}
  const std::uint8_t* row(int y) const { return rgba + y * row_bytes; }

  const std::uint8_t* rgba;
  int width, height;
  std::size_t row_bytes, stream_row;
  bool runs_from_above;  // not when a row is longer than deflate's window
  Symbol before, above;
};

/// `literals` pixels as bytes, then a run of `run` pixels (none at a row's end) copied from the
/// pixel before or from the row above.
struct Token {
  std::uint32_t literals;
  std::uint8_t run;
  bool from_above;
};

struct SymbolCounts {
  std::array<std::uint32_t, kLitLenSymbols> lit_len{};
  std::array<std::uint32_t, kDistanceSymbols> distance{};
};

/// Tokens for rows [first, first + rows) and the counts of the symbols they make. Greedy: at each
/// pixel the longer run, on a tie the one from the pixel before (no extra bits), none when neither
/// covers a pixel.
void scan(const Frame& frame, int first, int rows, Token* token, SymbolCounts* counts) {
  // Locals the compiler keeps in registers (stores through `token` could alias the frame's
  // ints), and a count table per channel: the three bytes of a grey pixel, counted in one table,
  // would each wait for the one before.
  const int width = frame.width;
  const bool runs_from_above = frame.runs_from_above;
  const int before_symbol = frame.before.symbol, above_symbol = frame.above.symbol;
  std::array<std::array<std::uint32_t, 256>, 3> channel{};
  SymbolCounts runs;
  for (int y = first; y < first + rows; ++y) {
    const std::uint8_t* row = frame.row(y);
    const std::uint8_t* up = y > 0 && runs_from_above ? frame.row(y - 1) : nullptr;
    std::uint32_t literals = 0;
    for (int x = 0; x < width;) {
      const std::uint8_t* pixel = row + 4 * x;
      // One branch for a literal, where the next pixel is hard to predict.
      const std::uint32_t rgb = load_le32(pixel) & kRgb;
      const bool same_before = x > 0 && (load_le32(pixel - 4) & kRgb) == rgb;
      const bool same_above = up && (load_le32(up + 4 * x) & kRgb) == rgb;
      if (!(same_before | same_above)) {
        ++channel[0][pixel[0]], ++channel[1][pixel[1]], ++channel[2][pixel[2]];
        ++literals, ++x;
        continue;
      }
      const int most = std::min(kMaxRun, width - x);
      const int before = same_before ? 1 + equal_pixels(pixel + 4, pixel, most - 1) : 0;
      const int above =
          same_above && before < most ? 1 + equal_pixels(pixel + 4, up + 4 * x + 4, most - 1) : 0;
      const bool from_above = above > before;
      const int run = from_above ? above : before;
      *token++ = {literals, static_cast<std::uint8_t>(run), from_above};
      ++runs.lit_len[kRunLength[run].symbol];
      ++runs.distance[from_above ? above_symbol : before_symbol];
      literals = 0;
      x += run;
    }
    if (literals > 0) *token++ = {literals, 0, false};
  }
  counts->lit_len[0] += static_cast<std::uint32_t>(rows);  // the filter bytes
  for (int s = 0; s < kLitLenSymbols; ++s)
    counts->lit_len[s] +=
        runs.lit_len[s] + (s < 256 ? channel[0][s] + channel[1][s] + channel[2][s] : 0);
  for (int s = 0; s < kDistanceSymbols; ++s) counts->distance[s] += runs.distance[s];
}

/// The Huffman codes of a block made for its symbol counts, and the header that sends them: the
/// code lengths, as runs (16 repeats the last length 3-6 times, 17 and 18 stand for 3-10 and
/// 11-138 zeros) in a code of their own.
class DynamicCodes {
 public:
  explicit DynamicCodes(const SymbolCounts& counts) {
    std::array<std::uint8_t, kLitLenSymbols + kDistanceSymbols> lengths;
    code_lengths(counts.lit_len.data(), kLitLenSymbols, kMaxCodeLength, lengths.data());
    code_lengths(counts.distance.data(), kDistanceSymbols, kMaxCodeLength,
                 lengths.data() + kLitLenSymbols);
    canonical_codes(lengths.data(), kLitLenSymbols, lit_len.data());
    canonical_codes(lengths.data() + kLitLenSymbols, kDistanceSymbols, distance.data());
    bits_ = 0;
    for (int s = 0; s < kLitLenSymbols; ++s) {
      const unsigned extra = s >= kFirstLength ? kLengthExtraBits[s - kFirstLength] : 0;
      bits_ += std::size_t{counts.lit_len[s]} * (lit_len[s].length + extra);
    }
    for (int s = 0; s < kDistanceSymbols; ++s)
      bits_ += std::size_t{counts.distance[s]} * (distance[s].length + distance_extra_bits(s));

    // Trailing unused codes are left out; the distance lengths follow the literal/length ones.
    lit_len_count_ = kLitLenSymbols;
    while (lengths[lit_len_count_ - 1] == 0) --lit_len_count_;
    distance_count_ = kDistanceSymbols;
    while (distance_count_ > 1 && lengths[kLitLenSymbols + distance_count_ - 1] == 0)
      --distance_count_;
    std::copy_n(lengths.begin() + kLitLenSymbols, distance_count_,
                lengths.begin() + lit_len_count_);
    const int total = lit_len_count_ + distance_count_;
    for (int i = 0; i < total;) {
      const std::uint8_t length = lengths[i];
      int repeat = 1;
      while (i + repeat < total && lengths[i + repeat] == length) ++repeat;
      i += repeat;
      if (length == 0) {
        for (; repeat >= 11; repeat -= std::min(repeat, 138)) add(18, std::min(repeat, 138) - 11);
        if (repeat >= 3) {
          add(17, repeat - 3);
          repeat = 0;
        }
      } else {
        add(length, 0);
        for (--repeat; repeat >= 3; repeat -= std::min(repeat, 6)) add(16, std::min(repeat, 6) - 3);
      }
      for (; repeat > 0; --repeat) add(length, 0);
    }
    std::array<std::uint32_t, kCodeLengthSymbols> header_counts{};
    for (int i = 0; i < header_size_; ++i) ++header_counts[header_[i].symbol];
    code_lengths(header_counts.data(), kCodeLengthSymbols, kMaxCodeLengthLength,
                 header_lengths_.data());
    canonical_codes(header_lengths_.data(), kCodeLengthSymbols, header_codes_.data());
    header_lengths_count_ = kCodeLengthSymbols;
    while (header_lengths_count_ > 4 &&
           header_lengths_[kCodeLengthOrder[header_lengths_count_ - 1]] == 0)
      --header_lengths_count_;
    bits_ += 3 + 5 + 5 + 4 + 3 * static_cast<std::size_t>(header_lengths_count_);
    for (int i = 0; i < header_size_; ++i)
      bits_ += header_codes_[header_[i].symbol].length + kRepeatBits[header_[i].symbol];
  }

  /// The block's size in bits, header included.
  std::size_t bits() const { return bits_; }

  void write_header(BitWriter& out, bool final) const {
    out.add(final ? 1 : 0, 1);
    out.add(2, 2);  // dynamic codes
    out.add(static_cast<std::uint64_t>(lit_len_count_ - kFirstLength), 5);
    out.add(static_cast<std::uint64_t>(distance_count_ - 1), 5);
    out.put(static_cast<std::uint64_t>(header_lengths_count_ - 4), 4);
    for (int i = 0; i < header_lengths_count_; ++i)
      out.put(header_lengths_[kCodeLengthOrder[i]], 3);
    for (int i = 0; i < header_size_; ++i) {
      const Code& code = header_codes_[header_[i].symbol];
      out.add(code.bits, code.length);
      out.put(header_[i].repeat, kRepeatBits[header_[i].symbol]);
    }
  }

  std::array<Code, kLitLenSymbols> lit_len;
  std::array<Code, kDistanceSymbols> distance;

 private:
  struct Entry {
    std::uint8_t symbol, repeat;
  };
  void add(int symbol, int repeat) {
    header_[header_size_++] = {static_cast<std::uint8_t>(symbol),
                               static_cast<std::uint8_t>(repeat)};
  }

  std::size_t bits_;
  int lit_len_count_, distance_count_, header_lengths_count_;
  std::array<Entry, kLitLenSymbols + kDistanceSymbols> header_;
  int header_size_ = 0;
  std::array<std::uint8_t, kCodeLengthSymbols> header_lengths_;
  std::array<Code, kCodeLengthSymbols> header_codes_;
};

void write_dynamic_block(BitWriter& out, bool final, const DynamicCodes& codes, const Frame& frame,
                         int first, int rows, const Token* token) {
  BitWriter bits = out;  // a local: its state stays in registers, byte stores cannot alias it
  codes.write_header(bits, final);
  // A run's whole code, length and distance with their extra bits, at most 48 bits.
  const auto run_code = [&](int pixels, const Symbol& distance) {
    const Symbol& length = kRunLength[pixels];
    const Code& l = codes.lit_len[length.symbol];
    const Code& d = codes.distance[distance.symbol];
    Code code{l.bits | std::uint64_t{length.extra} << l.length, l.length + length.extra_bits};
    code.bits |= (d.bits | std::uint64_t{distance.extra} << d.length) << code.length;
    code.length += d.length + distance.extra_bits;
    return code;
  };
  std::array<Code, kMaxRun + 1> from_before, from_above;
  for (int pixels = 1; pixels <= kMaxRun; ++pixels) {
    from_before[pixels] = run_code(pixels, frame.before);
    if (frame.runs_from_above) from_above[pixels] = run_code(pixels, frame.above);
  }
  const Code* literal = codes.lit_len.data();
  for (int y = first; y < first + rows; ++y) {
    bits.put(literal[0].bits, literal[0].length);  // filter byte: none
    const std::uint8_t* pixel = frame.row(y);
    for (const std::uint8_t* end = pixel + frame.row_bytes; pixel < end; ++token) {
      for (std::uint32_t i = 0; i < token->literals; ++i, pixel += 4) {
        bits.add(literal[pixel[0]].bits, literal[pixel[0]].length);
        bits.add(literal[pixel[1]].bits, literal[pixel[1]].length);
        bits.put(literal[pixel[2]].bits, literal[pixel[2]].length);
      }
      if (token->run > 0) {
        const Code& run = (token->from_above ? from_above : from_before)[token->run];
        bits.put(run.bits, run.length);
        pixel += 4 * token->run;
      }
    }
  }
  bits.put(codes.lit_len[kEndOfBlock].bits, codes.lit_len[kEndOfBlock].length);
  out = bits;
}

/// The rows' stream bytes as stored blocks of up to kStoredMax bytes.
void write_stored_blocks(BitWriter& out, bool final, const Frame& frame, int first, int rows) {
  std::vector<std::uint8_t> stream(rows * frame.stream_row);
  std::uint8_t* s = stream.data();
  for (int y = first; y < first + rows; ++y) {
    *s++ = 0;  // filter byte: none
    const std::uint8_t* pixel = frame.row(y);
    for (int x = 0; x < frame.width; ++x, pixel += 4, s += 3) std::memcpy(s, pixel, 3);
  }
  for (std::size_t from = 0; from < stream.size();) {
    const std::size_t n = std::min(kStoredMax, stream.size() - from);
    out.add(final && from + n == stream.size() ? 1 : 0, 1);
    out.put(0, 2);  // stored
    std::uint8_t* p = out.align();
    const std::uint16_t length = static_cast<std::uint16_t>(n), complement = ~length;
    p[0] = static_cast<std::uint8_t>(length), p[1] = static_cast<std::uint8_t>(length >> 8);
    p[2] = static_cast<std::uint8_t>(complement), p[3] = static_cast<std::uint8_t>(complement >> 8);
    std::memcpy(p + 4, stream.data() + from, n);
    out.resume_at(p + 4 + n);
    from += n;
  }
}

std::size_t rows_per_block(const Frame& frame) {
  return std::max<std::size_t>(1, kBlockBytes / frame.stream_row);
}

/// Bytes enough for the zlib stream of a frame: no block is larger than stored (5 bytes of
/// header per kStoredMax bytes), plus a byte per block for padding.
std::size_t zlib_size_bound(const Frame& frame) {
  const std::size_t stream = frame.stream_row * frame.height;
  const std::size_t blocks = frame.height / rows_per_block(frame) + 1;
  constexpr std::size_t kHeaderAndAdler = 2 + 4, kSpare = 8;  // kSpare for BitWriter::flush
  return stream + 6 * (stream / kStoredMax + blocks) + kHeaderAndAdler + kSpare;
}

/// Writes the zlib stream of the frame's rows into `out` (zlib_size_bound bytes); returns its
/// size.
std::size_t deflate_rows(const Frame& frame, std::uint8_t* out) {
  out[0] = 0x78, out[1] = 0x01;  // deflate with a 32 KiB window, fastest
  BitWriter bits(out + 2);
  const int block_rows = static_cast<int>(rows_per_block(frame));
  auto tokens = std::make_unique_for_overwrite<Token[]>(static_cast<std::size_t>(block_rows) *
                                                        (frame.width + 1u));
  std::uint32_t adler = 1;
  // Block by block, so that its rows, read three times, stay in cache.
  for (int first = 0; first < frame.height; first += block_rows) {
    const int rows = std::min(block_rows, frame.height - first);
    const bool final = first + rows == frame.height;
    SymbolCounts counts;
    counts.lit_len[kEndOfBlock] = 1;
    scan(frame, first, rows, tokens.get(), &counts);
    const DynamicCodes codes(counts);
    const std::size_t stored = rows * frame.stream_row, pieces = (stored - 1) / kStoredMax + 1;
    if (codes.bits() < 8 * (stored + 5 * pieces))
      write_dynamic_block(bits, final, codes, frame, first, rows, tokens.get());
    else
      write_stored_blocks(bits, final, frame, first, rows);
    adler = adler32_rows(adler, frame.row(first), frame.width, rows);
  }
  std::uint8_t* end = bits.align();
  store_be32(end, adler);
  return static_cast<std::size_t>(end + 4 - out);
}

/// One PNG chunk: length, type, data, and the CRC of type and data.
bool write_chunk(std::FILE* file, const char* type, const std::uint8_t* data, std::size_t size) {
  std::uint8_t length[4], crc[4];
  store_be32(length, static_cast<std::uint32_t>(size));
  // IEND has no data, and neither crc32_z (it would start afresh) nor fwrite take a null buffer.
  const bool empty = size == 0;
  uLong sum = crc32(0, reinterpret_cast<const Bytef*>(type), 4);
  if (!empty) sum = crc32_z(sum, data, size);
  store_be32(crc, static_cast<std::uint32_t>(sum));
  return std::fwrite(length, 1, 4, file) == 4 && std::fwrite(type, 1, 4, file) == 4 &&
         (empty || std::fwrite(data, 1, size, file) == size) && std::fwrite(crc, 1, 4, file) == 4;
}

/// One PNG chunk, as write_chunk writes it, appended to `out`.
void append_chunk(std::string& out, const char* type, const std::uint8_t* data, std::size_t size) {
  std::uint8_t length[4], crc[4];
  store_be32(length, static_cast<std::uint32_t>(size));
  uLong sum = crc32(0, reinterpret_cast<const Bytef*>(type), 4);
  if (size > 0) sum = crc32_z(sum, data, size);
  store_be32(crc, static_cast<std::uint32_t>(sum));
  out.append(reinterpret_cast<const char*>(length), 4);
  out.append(type, 4);
  if (size > 0) out.append(reinterpret_cast<const char*>(data), size);
  out.append(reinterpret_cast<const char*>(crc), 4);
}

/// The PNG file: signature, header, the zlib stream in IDAT chunks (one but for huge images:
/// chunks are at most 2^31 - 1 bytes) and the end.
bool write_file(std::FILE* file, const Frame& frame, const std::uint8_t* zlib, std::size_t size) {
  constexpr std::size_t kMaxChunk = 0x7fffffff;
  constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  std::uint8_t header[13] = {};
  store_be32(header, static_cast<std::uint32_t>(frame.width));
  store_be32(header + 4, static_cast<std::uint32_t>(frame.height));
  header[8] = 8, header[9] = 2;  // 8-bit RGB; deflate, the standard filters, no interlace
  bool written = std::fwrite(kSignature, 1, 8, file) == 8 && write_chunk(file, "IHDR", header, 13);
  for (std::size_t from = 0; written && from < size; from += kMaxChunk)
    written = write_chunk(file, "IDAT", zlib + from, std::min(kMaxChunk, size - from));
  return written && write_chunk(file, "IEND", nullptr, 0);
}

// The reader. libpng reports errors by longjmp. The functions that set the jump point hold only
// plain data, so no destructor is skipped; the message lands here and becomes an exception
// afterwards.
struct ErrorSink {
  char message[256] = "";
};

void on_error(png_structp png, png_const_charp message) {
  auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

struct File {
  std::FILE* handle;
  ~File() {
    if (handle) std::fclose(handle);
  }
};

bool decode(std::FILE* file, Image* image, std::vector<png_bytep>* rows, ErrorSink* sink) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, sink, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(sink->message, sizeof sink->message, "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  // Whatever the file holds, deliver 8-bit RGBA.
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_filler(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  image->width = static_cast<int>(png_get_image_width(png, info));
  image->height = static_cast<int>(png_get_image_height(png, info));
  image->rgba.assign(static_cast<std::size_t>(image->width) * image->height * 4, 0);
  rows->resize(static_cast<std::size_t>(image->height));
  for (std::size_t y = 0; y < rows->size(); ++y)
    (*rows)[y] = image->rgba.data() + y * static_cast<std::size_t>(image->width) * 4;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png(const std::string& path, const std::uint8_t* rgba, int width, int height) {
  if (width <= 0 || height <= 0) throw std::runtime_error("write_png " + path + ": empty image");
  const Frame frame(rgba, width, height);
  std::unique_ptr<std::uint8_t[]> zlib;
  try {
    zlib = std::make_unique_for_overwrite<std::uint8_t[]>(zlib_size_bound(frame));
  } catch (const std::bad_alloc&) {
    throw std::runtime_error("write_png " + path + ": out of memory");
  }
  const std::size_t size = deflate_rows(frame, zlib.get());
  // Encoded before the file is opened, and written under a temporary name: no half-written
  // frame, even when the run is killed.
  try {
    write_file_atomically(
        path, [&](std::FILE* file) { return write_file(file, frame, zlib.get(), size); });
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("write_png: ") + e.what());
  }
}

std::string encode_png(const std::uint8_t* rgba, int width, int height) {
  if (width <= 0 || height <= 0) throw std::runtime_error("encode_png: empty image");
  const Frame frame(rgba, width, height);
  std::unique_ptr<std::uint8_t[]> zlib;
  try {
    zlib = std::make_unique_for_overwrite<std::uint8_t[]>(zlib_size_bound(frame));
  } catch (const std::bad_alloc&) {
    throw std::runtime_error("encode_png: out of memory");
  }
  const std::size_t size = deflate_rows(frame, zlib.get());
  constexpr std::size_t kMaxChunk = 0x7fffffff;
  constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  std::uint8_t header[13] = {};
  store_be32(header, static_cast<std::uint32_t>(frame.width));
  store_be32(header + 4, static_cast<std::uint32_t>(frame.height));
  header[8] = 8, header[9] = 2;  // as write_file
  std::string out;
  out.reserve(size + 64);
  out.append(reinterpret_cast<const char*>(kSignature), 8);
  append_chunk(out, "IHDR", header, 13);
  for (std::size_t from = 0; from < size; from += kMaxChunk)
    append_chunk(out, "IDAT", zlib.get() + from, std::min(kMaxChunk, size - from));
  append_chunk(out, "IEND", nullptr, 0);
  return out;
}

Image read_png(const std::string& path) {
  File file{std::fopen(path.c_str(), "rb")};
  if (!file.handle)
    throw std::runtime_error("read_png: cannot open " + path + ": " + std::strerror(errno));
  Image image;
  std::vector<png_bytep> rows;
  ErrorSink sink;
  if (!decode(file.handle, &image, &rows, &sink))
    throw std::runtime_error("read_png " + path + ": " + sink.message);
  return image;
}

}  // namespace saltation::render
