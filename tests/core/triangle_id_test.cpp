#include "spherelet/core/triangle_id.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace spherelet {
namespace {

constexpr int kMaxLevel = TriangleId::kMaxLevel;

// Number of faces at `level` over all 20 possible roots.
uint64_t id_count(int level) {
  return uint64_t{TriangleId::kMaxRoots} << (2 * level);
}

TriangleId random_id(std::mt19937_64& rng, int level) {
  std::uniform_int_distribution<uint64_t> index(0, id_count(level) - 1);
  return TriangleId::from_index(level, index(rng));
}

// Expects the text to be refused with some reason, and without crashing when no reason is asked.
void expect_rejected(std::string_view text) {
  std::string error;
  EXPECT_FALSE(TriangleId::parse(text, &error).has_value()) << "accepted \"" << text << "\"";
  EXPECT_FALSE(error.empty()) << "no reason for \"" << text << "\"";
  EXPECT_FALSE(TriangleId::parse(text).has_value());
}

TEST(TriangleIdTest, RootLayoutIsRootThenSentinel) {
  EXPECT_EQ(TriangleId::root(0).raw(), uint64_t{1} << 58);
  EXPECT_EQ(TriangleId::root(7).raw(), (uint64_t{7} << 59) | (uint64_t{1} << 58));
  EXPECT_EQ(TriangleId::root(19).level(), 0);
  EXPECT_EQ(TriangleId::root(19).root_index(), 19u);
}

TEST(TriangleIdTest, DeepestLevelPutsSentinelInBitZero) {
  TriangleId id = TriangleId::root(3);
  for (int k = 0; k < kMaxLevel; ++k) id = id.child(1);
  EXPECT_EQ(id.level(), kMaxLevel);
  EXPECT_EQ(id.raw() & 1, 1u);
  EXPECT_TRUE(id.valid());
}

TEST(TriangleIdTest, ValidRejectsMalformedRawValues) {
  EXPECT_FALSE(TriangleId().valid());
  EXPECT_FALSE(TriangleId::from_raw(0).valid());
  EXPECT_FALSE(TriangleId::from_raw((uint64_t{20} << 59) | (uint64_t{1} << 58)).valid());
  EXPECT_FALSE(TriangleId::from_raw((uint64_t{31} << 59) | (uint64_t{1} << 58)).valid());
  // A sentinel at an odd distance below the root bits, or inside the root bits.
  EXPECT_FALSE(TriangleId::from_raw(uint64_t{1} << 57).valid());
  EXPECT_FALSE(TriangleId::from_raw(uint64_t{1} << 59).valid());
  EXPECT_FALSE(TriangleId::from_raw((uint64_t{2} << 59) | 2).valid());
  EXPECT_TRUE(TriangleId::from_raw((uint64_t{2} << 59) | 1).valid());
}

TEST(TriangleIdTest, TextRoundTripsForRandomIdsAtEveryLevel) {
  std::mt19937_64 rng(1);
  for (int level = 0; level <= kMaxLevel; ++level) {
    for (int n = 0; n < 200; ++n) {
      const TriangleId id = random_id(rng, level);
      const std::string text = id.to_string();
      ASSERT_EQ(text.size(), level == 0 ? 2u : 3u + level) << text;
      std::string error;
      const auto back = TriangleId::parse(text, &error);
      ASSERT_TRUE(back.has_value()) << text << ": " << error;
      EXPECT_EQ(*back, id) << text;
    }
  }
}

TEST(TriangleIdTest, TextNamesRootThenChildrenFromTheTop) {
  const TriangleId id = TriangleId::root(7).child(0).child(3).child(1).child(2);
  EXPECT_EQ(id.to_string(), "07-0312");
  EXPECT_EQ(TriangleId::root(7).to_string(), "07");
  EXPECT_EQ(TriangleId::parse("07-0312"), id);
  EXPECT_EQ(TriangleId::parse("19"), TriangleId::root(19));
  EXPECT_EQ(TriangleId::parse("00"), TriangleId::root(0));
}

TEST(TriangleIdTest, ParseAcceptsTwentyNineLevels) {
  const auto id = TriangleId::parse("19-" + std::string(29, '3'));
  ASSERT_TRUE(id.has_value());
  EXPECT_EQ(id->level(), kMaxLevel);
  EXPECT_EQ(id->index(), id_count(kMaxLevel) - 1);
}

TEST(TriangleIdTest, ParseRejectsEmpty) {
  expect_rejected("");
}

TEST(TriangleIdTest, ParseRejectsOneDigit) {
  expect_rejected("7");
  expect_rejected("0");
}

TEST(TriangleIdTest, ParseRejectsRootTwentyAndAbove) {
  expect_rejected("20");
  expect_rejected("99");
  expect_rejected("20-0");
  expect_rejected("99-0123");
}

TEST(TriangleIdTest, ParseRejectsDigitFour) {
  expect_rejected("07-4");
  expect_rejected("07-0124");
  expect_rejected("07-9");
}

TEST(TriangleIdTest, ParseRejectsLevelThirty) {
  expect_rejected("07-" + std::string(30, '0'));
  expect_rejected("19-" + std::string(30, '3'));
}

TEST(TriangleIdTest, ParseRejectsOverlongText) {
  expect_rejected("07-" + std::string(1000, '1'));
  expect_rejected(std::string(1 << 20, '0'));
  expect_rejected("070");
  expect_rejected("007");
}

TEST(TriangleIdTest, ParseRejectsDashWithoutDigits) {
  expect_rejected("07-");
  expect_rejected("-");
  expect_rejected("07--1");
}

TEST(TriangleIdTest, ParseRejectsTrailingGarbage) {
  expect_rejected("07-01x");
  expect_rejected("07x");
  expect_rejected("07-01-2");
  expect_rejected("07-01/");
  expect_rejected(std::string_view("07-01\0", 6));
}

TEST(TriangleIdTest, ParseRejectsWhitespace) {
  expect_rejected(" 07");
  expect_rejected("07 ");
  expect_rejected("07-01 ");
  expect_rejected("07- 1");
  expect_rejected("0 7");
  expect_rejected("07-01\n");
  expect_rejected("\t07");
}

TEST(TriangleIdTest, ParseRejectsSignsAndShortRoots) {
  expect_rejected("+7");
  expect_rejected("-1");
  expect_rejected("+07");
  expect_rejected("-07");
  expect_rejected("7-0");
}

TEST(TriangleIdTest, ParseRejectsNonAsciiBytes) {
  expect_rejected("\xd9\xa0\xd9\xa7");  // Arabic-Indic digits zero and seven
  expect_rejected("07-\xef\xbc\x91");   // fullwidth digit one
  expect_rejected("0\xb7");             // a lone high byte
  expect_rejected("07-0\xff");          // a byte that is never UTF-8
  expect_rejected(
      "\xef\xbb\xbf"
      "07");  // byte order mark
}

// Random bytes from the alphabet of the text form and its neighbours: never a crash, and what is
// accepted is exactly the canonical text of the id it names.
TEST(TriangleIdTest, ParseOfRandomTextIsCanonicalOrRefused) {
  std::mt19937_64 rng(2);
  const std::string alphabet = "0123456789-+ x\xff";
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1), length(0, 36);
  int accepted = 0;
  for (int n = 0; n < 20000; ++n) {
    std::string text(length(rng), ' ');
    for (char& c : text) c = alphabet[pick(rng)];
    if (n % 2 == 0 && text.size() >= 3) text.replace(0, 3, "1" + std::string(1, text[1]) + "-");
    std::string error;
    const auto id = TriangleId::parse(text, &error);
    if (id) {
      ++accepted;
      EXPECT_EQ(id->to_string(), text);
      EXPECT_TRUE(id->valid());
    } else {
      EXPECT_FALSE(error.empty()) << text;
    }
  }
  EXPECT_GT(accepted, 0);
}

TEST(TriangleIdTest, ChildAndParentAreInverse) {
  std::mt19937_64 rng(3);
  for (int level = 0; level < kMaxLevel; ++level) {
    for (int n = 0; n < 50; ++n) {
      const TriangleId id = random_id(rng, level);
      for (int c = 0; c < 4; ++c) {
        const TriangleId child = id.child(c);
        ASSERT_TRUE(child.valid());
        EXPECT_EQ(child.level(), level + 1);
        EXPECT_EQ(child.parent(), id);
        EXPECT_EQ(child.parent(level), id);
        EXPECT_EQ(child.child_position(level + 1), c);
        EXPECT_EQ(child.root_index(), id.root_index());
        EXPECT_EQ(child.index(), 4 * id.index() + static_cast<uint64_t>(c));
      }
    }
  }
}

TEST(TriangleIdTest, ParentAtLevelIsRepeatedParent) {
  std::mt19937_64 rng(4);
  for (int n = 0; n < 200; ++n) {
    const TriangleId id = random_id(rng, kMaxLevel);
    TriangleId up = id;
    for (int k = kMaxLevel; k >= 0; --k) {
      EXPECT_EQ(id.parent(k), up);
      EXPECT_EQ(up.level(), k);
      if (k > 0) {
        EXPECT_EQ(id.child_position(k), up.child_position(k));
        up = up.parent();
      }
    }
    EXPECT_EQ(up, TriangleId::root(id.root_index()));
  }
}

TEST(TriangleIdTest, IndexIsRootTimesFourToTheLevelPlusPath) {
  std::mt19937_64 rng(5);
  for (int level = 0; level <= kMaxLevel; ++level) {
    for (int n = 0; n < 50; ++n) {
      const TriangleId id = random_id(rng, level);
      uint64_t path = 0;
      for (int k = 1; k <= level; ++k)
        path = 4 * path + static_cast<uint64_t>(id.child_position(k));
      EXPECT_EQ(id.index(), (uint64_t{id.root_index()} << (2 * level)) + path);
      EXPECT_EQ(TriangleId::from_index(level, id.index()), id);
    }
  }
}

TEST(TriangleIdTest, FromIndexCoversEveryFaceOfALevelOnce) {
  for (int level = 0; level <= 3; ++level) {
    for (uint64_t i = 0; i < id_count(level); ++i) {
      const TriangleId id = TriangleId::from_index(level, i);
      ASSERT_TRUE(id.valid());
      EXPECT_EQ(id.level(), level);
      EXPECT_EQ(id.index(), i);
    }
  }
  EXPECT_EQ(TriangleId::from_index(kMaxLevel, id_count(kMaxLevel) - 1).root_index(), 19u);
}

TEST(TriangleIdTest, ContainsItselfAndDescendantsOnly) {
  std::mt19937_64 rng(6);
  for (int level = 0; level < 20; ++level) {
    const TriangleId id = random_id(rng, level);
    EXPECT_TRUE(id.contains(id));
    TriangleId deep = id;
    for (int k = level; k < kMaxLevel; ++k) {
      deep = deep.child(static_cast<int>(rng() % 4));
      EXPECT_TRUE(id.contains(deep));
      EXPECT_FALSE(deep.contains(id));
    }
    if (level > 0) {
      EXPECT_TRUE(id.parent().contains(id));
      EXPECT_FALSE(id.contains(id.parent()));
      // A sibling and its descendants are outside.
      const TriangleId sibling = id.parent().child((id.child_position(level) + 1) % 4);
      EXPECT_FALSE(id.contains(sibling));
      EXPECT_FALSE(id.contains(sibling.range_min(kMaxLevel)));
      EXPECT_FALSE(id.contains(sibling.range_max(kMaxLevel)));
    }
    EXPECT_FALSE(id.contains(TriangleId()));
  }
}

TEST(TriangleIdTest, RangeIsFirstAndLastDescendantInQuadtreeOrder) {
  std::mt19937_64 rng(7);
  for (int level = 0; level <= kMaxLevel; ++level) {
    const TriangleId id = random_id(rng, level);
    EXPECT_EQ(id.range_min(level), id);
    EXPECT_EQ(id.range_max(level), id);
    TriangleId first = id, last = id;
    for (int k = level; k < kMaxLevel; ++k) {
      first = first.child(0);
      last = last.child(3);
      EXPECT_EQ(id.range_min(k + 1), first);
      EXPECT_EQ(id.range_max(k + 1), last);
      const uint64_t span = uint64_t{1} << (2 * (k + 1 - level));
      EXPECT_EQ(first.index(), id.index() * span);
      EXPECT_EQ(last.index() - first.index(), span - 1);
      EXPECT_TRUE(id.contains(first) && id.contains(last));
    }
    // The faces just outside the deepest range are not contained.
    const uint64_t lo = id.range_min(kMaxLevel).index(), hi = id.range_max(kMaxLevel).index();
    if (lo > 0) {
      EXPECT_FALSE(id.contains(TriangleId::from_index(kMaxLevel, lo - 1)));
    }
    if (hi + 1 < id_count(kMaxLevel)) {
      EXPECT_FALSE(id.contains(TriangleId::from_index(kMaxLevel, hi + 1)));
    }
  }
}

TEST(TriangleIdTest, OrderWithinALevelIsQuadtreeOrder) {
  std::mt19937_64 rng(8);
  for (int level = 0; level <= kMaxLevel; ++level) {
    std::vector<TriangleId> ids;
    for (int n = 0; n < 100; ++n) ids.push_back(random_id(rng, level));
    std::vector<TriangleId> by_value = ids, by_index = ids, by_text = ids;
    std::sort(by_value.begin(), by_value.end());
    std::sort(by_index.begin(), by_index.end(),
              [](TriangleId a, TriangleId b) { return a.index() < b.index(); });
    // The text form sorts the same way, so names can be range-scanned as strings too.
    std::sort(by_text.begin(), by_text.end(),
              [](TriangleId a, TriangleId b) { return a.to_string() < b.to_string(); });
    EXPECT_EQ(by_value, by_index);
    EXPECT_EQ(by_value, by_text);
  }
  EXPECT_LT(TriangleId::from_index(2, 5), TriangleId::from_index(2, 6));
  EXPECT_LT(TriangleId::root(0).range_max(kMaxLevel), TriangleId::root(1).range_min(kMaxLevel));
}

TEST(TriangleIdTest, ParentSortsBetweenItsChildren) {
  // As in S2: a triangle's value lies between its first two and last two children.
  const TriangleId id = TriangleId::parse("05-123").value();
  EXPECT_LT(id.child(1), id);
  EXPECT_LT(id, id.child(2));
}

TEST(TriangleId, InvalidIdsAnswerHarmlesslyInsteadOfShiftingOutOfRange) {
  const TriangleId zero = TriangleId::from_raw(0);
  EXPECT_FALSE(zero.valid());
  EXPECT_EQ(zero.level(), -1);
  EXPECT_EQ(zero.index(), 0u);
  const TriangleId deepest = TriangleId::from_index(TriangleId::kMaxLevel, 12345);
  EXPECT_FALSE(deepest.child(0).valid());
  EXPECT_FALSE(TriangleId::root(3).range_max(TriangleId::kMaxLevel + 1).valid());
  EXPECT_FALSE(TriangleId::root(3).range_min(TriangleId::kMaxLevel + 1).valid());
}

}  // namespace
}  // namespace spherelet
