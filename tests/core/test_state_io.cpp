// The bytes of a checkpoint: what is written is read back bit for bit, and a file cut short or
// holding parts the reader's object lacks is refused with the file's name, never read past.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/state_io.h"

using namespace saltation;

namespace {

// A class with state of its own, as World holds Grains.
struct Inner {
  std::vector<double> values;
  long count = 0;
  void save(StateWriter& out) const { out(values, count); }
  void load(StateReader& in) { in(values, count); }
};

}  // namespace

TEST(StateIo, WhatIsWrittenIsReadBackBitForBit) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  const Inner inner{{1.0 / 3.0, -0.0, tiny, std::numeric_limits<double>::infinity()}, -7};
  const std::vector<std::string> words = {"", "grain", std::string(3, '\0')};
  const std::optional<Inner> present = Inner{{2.5}, 1};
  StateWriter out;
  out(3.0, static_cast<std::uint8_t>(9), true, std::string("tag"), inner, words, present);

  double d = 0;
  std::uint8_t byte = 0;
  bool flag = false;
  std::string tag;
  Inner back;
  std::vector<std::string> words_back = {"left over"};
  std::optional<Inner> present_back = Inner{};
  StateReader in(out.bytes(), "test bytes");
  in(d, byte, flag, tag, back, words_back, present_back);
  EXPECT_TRUE(in.at_end());
  EXPECT_EQ(d, 3.0);
  EXPECT_EQ(byte, 9);
  EXPECT_TRUE(flag);
  EXPECT_EQ(tag, "tag");
  ASSERT_EQ(back.values.size(), 4u);
  EXPECT_EQ(back.values[0], 1.0 / 3.0);
  EXPECT_TRUE(std::signbit(back.values[1])) << "-0 stays -0";
  EXPECT_EQ(back.values[2], tiny);
  EXPECT_EQ(back.values[3], inner.values[3]);
  EXPECT_EQ(back.count, -7);
  EXPECT_EQ(words_back, words) << "the vector is replaced, not appended to";
  ASSERT_TRUE(present_back.has_value());
  EXPECT_EQ(present_back->values, std::vector<double>{2.5});
}

TEST(StateIo, BytesCutShortAreRefusedNamingTheirSource) {
  StateWriter out;
  out(std::vector<double>(100, 1.0), 5L);
  const std::string& bytes = out.bytes();
  for (const std::size_t keep :
       {std::size_t{0}, std::size_t{4}, std::size_t{8 + 400}, bytes.size() - 1}) {
    std::vector<double> v;
    long n = 0;
    StateReader in(std::string_view(bytes).substr(0, keep), "run.checkpoint");
    try {
      in(v, n);
      ADD_FAILURE() << "read " << keep << " of " << bytes.size() << " bytes";
    } catch (const StateError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("run.checkpoint: cut short", 0), 0u) << e.what();
    }
  }
  // A length beyond the bytes left is refused before anything is allocated for it.
  StateWriter huge;
  huge(std::numeric_limits<std::uint64_t>::max() / 2);
  std::vector<double> v;
  StateReader in(huge.bytes(), "run.checkpoint");
  EXPECT_THROW(in(v), StateError);
  EXPECT_TRUE(v.empty());
}

TEST(StateIo, APartTheReadersObjectLacksOrHasIsRefused) {
  StateWriter with, without;
  with(std::optional<Inner>(Inner{}));
  without(std::optional<Inner>());
  std::optional<Inner> absent, present = Inner{};
  StateReader a(with.bytes(), "a");
  EXPECT_THROW(a(absent), StateError) << "wind in the file, none in the run";
  StateReader b(without.bytes(), "b");
  EXPECT_THROW(b(present), StateError) << "no wind in the file, wind in the run";
}
