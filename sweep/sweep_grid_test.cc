#include "sweep/sweep_grid.h"

#include <cmath>

#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"

namespace glean::sweep {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

template <typename M>
M Parse(const std::string& text) {
  M m;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &m)) << text;
  return m;
}

glean::v1::TrainConfig TwoLayerBase() {
  return Parse<glean::v1::TrainConfig>(
      "name: 'b' seed: 7 architecture { layers { meta_prior: 0.01 } layers { meta_prior: 0.005 } "
      "w_init: 0.01 }");
}

TEST(GridValuesTest, ALogRangeKeepsItsEndsAndSpacesThePointsBetweenEvenly) {
  auto v =
      GridValues(Parse<glean::v1::ValueGrid>("log_range { from: 1e-5 to: 0.2 count: 6 }"), "g");
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->size(), 6u);
  EXPECT_EQ(v->front(), 1e-5);
  EXPECT_EQ(v->back(), 0.2);
  const double ratio = std::pow(0.2 / 1e-5, 1.0 / 5);
  for (int i = 1; i < 6; ++i) EXPECT_NEAR((*v)[i] / (*v)[i - 1], ratio, 1e-4 * ratio) << i;
}

TEST(GridValuesTest, RefusesWhatIsNotAGridNamingTheField) {
  EXPECT_THAT(GridValues(glean::v1::ValueGrid(), "meta_prior[0].grid").status().message(),
              HasSubstr("meta_prior[0].grid: empty"));
  EXPECT_THAT(
      GridValues(Parse<glean::v1::ValueGrid>("values: 0.1 values: -1"), "g").status().message(),
      HasSubstr("value 1 = -1"));
  EXPECT_THAT(
      GridValues(Parse<glean::v1::ValueGrid>("values: 0.1 values: 0.1"), "g").status().message(),
      HasSubstr("listed twice"));
  EXPECT_THAT(GridValues(Parse<glean::v1::ValueGrid>("log_range { from: 0 to: 1 count: 3 }"), "g")
                  .status()
                  .message(),
              HasSubstr("log_range.from = 0"));
  EXPECT_THAT(
      GridValues(Parse<glean::v1::ValueGrid>("log_range { from: 1 to: 2 count: 1001 }"), "g")
          .status()
          .message(),
      HasSubstr("count = 1001"));
  EXPECT_THAT(GridValues(Parse<glean::v1::ValueGrid>("values: nan"), "g").status().message(),
              HasSubstr("value 0 = nan"));
}

TEST(ExpandTrialsTest, TiedLayersFollowLayerOneAndSeedsAreInnermost) {
  auto config = Parse<glean::v1::SweepConfig>(
      "meta_prior { grid { values: 0.001 values: 0.1 } } meta_prior { times_layer_1: 0.5 } "
      "seeds: 0 seeds: 1");
  auto trials = ExpandTrials(config, TwoLayerBase());
  ASSERT_TRUE(trials.ok()) << trials.status();
  ASSERT_EQ(trials->size(), 4u);
  EXPECT_THAT((*trials)[0].meta_prior(), ElementsAre(0.001, 0.0005));
  EXPECT_EQ((*trials)[0].seed(), 0u);
  EXPECT_EQ((*trials)[1].seed(), 1u);
  EXPECT_EQ((*trials)[1].setting(), 0);
  EXPECT_THAT((*trials)[2].meta_prior(), ElementsAre(0.1, 0.05));
  EXPECT_EQ((*trials)[3].setting(), 1);
  EXPECT_EQ((*trials)[3].index(), 3);
  EXPECT_EQ((*trials)[3].w_init(), 0.01);  // the base config's
}

TEST(ExpandTrialsTest, UnnamedLayersKeepTheBaseRatioAndOwnGridsCross) {
  auto base = TwoLayerBase();
  auto kept =
      ExpandTrials(Parse<glean::v1::SweepConfig>("meta_prior { grid { values: 0.2 } }"), base);
  ASSERT_TRUE(kept.ok()) << kept.status();
  ASSERT_EQ(kept->size(), 1u);
  EXPECT_THAT((*kept)[0].meta_prior(), ElementsAre(0.2, 0.1));
  EXPECT_EQ((*kept)[0].seed(), 7u);

  auto crossed = ExpandTrials(
      Parse<glean::v1::SweepConfig>("meta_prior { grid { values: 0.1 values: 0.2 } } "
                                    "meta_prior { grid { values: 1 values: 2 values: 3 } } "
                                    "w_init { values: 0.01 values: 1 }"),
      base);
  ASSERT_TRUE(crossed.ok()) << crossed.status();
  EXPECT_EQ(crossed->size(), 12u);
  EXPECT_THAT((*crossed)[0].meta_prior(), ElementsAre(0.1, 1));
  EXPECT_EQ((*crossed)[1].w_init(), 1);
  EXPECT_THAT((*crossed)[2].meta_prior(), ElementsAre(0.1, 2));
  EXPECT_THAT((*crossed)[11].meta_prior(), ElementsAre(0.2, 3));
}

TEST(ExpandTrialsTest, RefusesABadGridNamingWhatIsWrong) {
  auto base = TwoLayerBase();
  EXPECT_THAT(ExpandTrials(glean::v1::SweepConfig(), base).status().message(),
              HasSubstr("meta_prior: no layer given"));
  EXPECT_THAT(ExpandTrials(Parse<glean::v1::SweepConfig>(
                               "meta_prior { grid { values: 1 } } meta_prior { grid { values: 1 "
                               "} } meta_prior { grid { values: 1 } }"),
                           base)
                  .status()
                  .message(),
              HasSubstr("3 layers given; the base config has 2"));
  EXPECT_THAT(ExpandTrials(Parse<glean::v1::SweepConfig>(
                               "meta_prior { grid { values: 1 } } seeds: 3 seeds: 3"),
                           base)
                  .status()
                  .message(),
              HasSubstr("seeds: a seed is listed twice"));
  EXPECT_THAT(ExpandTrials(Parse<glean::v1::SweepConfig>(
                               "meta_prior { grid { log_range { from: 1e-6 to: 1 count: 1000 } } }"
                               " meta_prior { grid { log_range { from: 1e-6 to: 1 count: 11 } } }"),
                           base)
                  .status()
                  .message(),
              HasSubstr("11000 trials; at most 10000"));
}

TEST(GridInWordsTest, NamesEveryAxis) {
  auto config = Parse<glean::v1::SweepConfig>(
      "meta_prior { grid { log_range { from: 1e-5 to: 0.2 count: 6 } } } seeds: 0 seeds: 1 "
      "epochs: 100");
  const std::string words = GridInWords(config, TwoLayerBase());
  EXPECT_THAT(words, HasSubstr("w1 in {1e-05, "));
  EXPECT_THAT(words, HasSubstr("0.2} (6 values)"));
  EXPECT_THAT(words, HasSubstr("w2 = 0.5 x w1"));
  EXPECT_THAT(words, HasSubstr("seeds {0, 1}"));
  EXPECT_THAT(words, HasSubstr("100 epochs"));
}

}  // namespace
}  // namespace glean::sweep
