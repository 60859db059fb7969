#include "args.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ogskel::cli {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

const std::vector<OptionSpec> kSpecs = {
    {"output", 'o', true}, {"k", 0, true}, {"raw", 0, false}, {"quiet", 'q', false}};

TEST(Args, ValuesInAllSpellings) {
  auto a = Args::Parse(kSpecs, {"in.ply", "--k", "12", "-o", "x.json", "--raw", "b.ply"});
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->Value("k"), "12");
  EXPECT_EQ(a->Value("output"), "x.json");
  EXPECT_TRUE(a->Has("raw"));
  EXPECT_FALSE(a->Has("quiet"));
  EXPECT_THAT(a->positionals(), ElementsAre("in.ply", "b.ply"));

  auto b = Args::Parse(kSpecs, {"--k=7", "-oout.ply", "-q", "--output-is-not-a-prefix"});
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  auto c = Args::Parse(kSpecs, {"--k=7", "-oout.ply", "-q", "--", "--raw", "-"});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->Value("k"), "7");
  EXPECT_EQ(c->Value("output"), "out.ply");
  EXPECT_TRUE(c->Has("quiet"));
  EXPECT_FALSE(c->Has("raw"));
  EXPECT_THAT(c->positionals(), ElementsAre("--raw", "-"));
  auto d = Args::Parse(kSpecs, {"-o=out.ply", "--output-", "x"});
  EXPECT_FALSE(d.ok());
  auto e = Args::Parse(kSpecs, {"--k=", "-o", "-"});
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->Value("k"), "");
  EXPECT_EQ(e->Value("output"), "-");
}

TEST(Args, StrictErrors) {
  auto unknown = Args::Parse(kSpecs, {"--bogus"});
  EXPECT_THAT(unknown.status().message(), HasSubstr("unknown option '--bogus'"));
  auto unknown_eq = Args::Parse(kSpecs, {"--bogus=3"});
  EXPECT_THAT(unknown_eq.status().message(), HasSubstr("unknown option '--bogus'"));
  auto unknown_short = Args::Parse(kSpecs, {"-x"});
  EXPECT_THAT(unknown_short.status().message(), HasSubstr("unknown option '-x'"));
  auto missing = Args::Parse(kSpecs, {"in", "--k"});
  EXPECT_THAT(missing.status().message(), HasSubstr("option '--k' needs a value"));
  auto swallowed = Args::Parse(kSpecs, {"-o", "--raw"});
  EXPECT_THAT(swallowed.status().message(), HasSubstr("option '-o' needs a value"));
  auto valued_switch = Args::Parse(kSpecs, {"--raw=yes"});
  EXPECT_THAT(valued_switch.status().message(), HasSubstr("'--raw' takes no value"));
  auto bundled = Args::Parse(kSpecs, {"-qq"});
  EXPECT_FALSE(bundled.ok());
  auto twice = Args::Parse(kSpecs, {"--k", "1", "--k=2"});
  EXPECT_THAT(twice.status().message(), HasSubstr("'--k' given twice"));
}

TEST(Args, ASwitchsValueGoesAfterTheEqualsSign) {
  const std::vector<OptionSpec> specs = {{"output", 'o', true}, {"recenter", 0, false, true}};
  auto inline_value = Args::Parse(specs, {"in.ply", "--recenter=false"});
  ASSERT_TRUE(inline_value.ok()) << inline_value.status();
  EXPECT_EQ(inline_value->Value("recenter"), "false");
  EXPECT_THAT(inline_value->positionals(), ElementsAre("in.ply"));
  // A separate `false` would be an input file named "false".
  auto separate = Args::Parse(specs, {"in.ply", "--recenter", "false", "-o", "x.json"});
  EXPECT_EQ(separate.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(separate.status().message(), HasSubstr("write --recenter=false"));
  // Any other next word is an input, as before.
  auto next_input = Args::Parse(specs, {"--recenter", "b.ply"});
  ASSERT_TRUE(next_input.ok()) << next_input.status();
  EXPECT_EQ(next_input->Value("recenter"), "true");
  EXPECT_THAT(next_input->positionals(), ElementsAre("b.ply"));
}

TEST(Args, TypedValues) {
  auto a = Args::Parse(kSpecs, {"--k", "12", "-o", "3.5"});
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a->GetUint("k", 0, 0, 100), 12u);
  EXPECT_EQ(*a->GetUint("raw", 9, 0, 100), 9u);  // absent: fallback
  EXPECT_THAT(a->GetUint("k", 0, 0, 10).status().message(), HasSubstr("out of range"));
  EXPECT_THAT(a->GetUint("output", 0, 0, 10).status().message(), HasSubstr("'3.5' for --output"));
  EXPECT_DOUBLE_EQ(*a->GetDouble("output", 0, 0, 10), 3.5);
  EXPECT_FALSE(a->GetDouble("output", 0, 0, 1).ok());

  EXPECT_EQ(ParseUint("0"), 0u);
  EXPECT_EQ(ParseUint("18446744073709551615"), UINT64_MAX);
  EXPECT_FALSE(ParseUint("18446744073709551616"));
  EXPECT_FALSE(ParseUint("-1"));
  EXPECT_FALSE(ParseUint("+1"));
  EXPECT_FALSE(ParseUint("1x"));
  EXPECT_FALSE(ParseUint(""));
  EXPECT_EQ(ParseDouble("-0.25"), -0.25);
  EXPECT_EQ(ParseDouble("1e3"), 1000);
  EXPECT_FALSE(ParseDouble("nan"));
  EXPECT_FALSE(ParseDouble("inf"));
  EXPECT_FALSE(ParseDouble("1.5.2"));
}

}  // namespace
}  // namespace ogskel::cli
