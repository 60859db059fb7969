// The option table (client/options) against the core's SkeletonizeOptions
// and the wire's JobOptions: an option added to, renamed in or removed from
// the core fails here until the table (and with it the CLI flags and the
// Python keywords) and the proto follow.
#include <cstddef>
#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/options/option_table.h"
#ifdef OGSKEL_TEST_PROTO
#include "ogskel/v1/convert.h"
#endif

namespace ogskel::options {
namespace {

using ::testing::HasSubstr;

// Debian's Abseil has its own string_view: compare messages as std::string.
std::string Msg(const absl::Status& s) { return std::string(s.message()); }

// The number of fields of an aggregate: the most initialisers `T{...}` takes.
struct AnyField {
  template <typename T>
  operator T() const;  // never defined: only used unevaluated
};
template <typename T, typename... A>
constexpr std::size_t FieldCount() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) {
    return FieldCount<T, A..., AnyField>();
  } else {
    return sizeof...(A);
  }
}

std::string ReadCoreHeaders() {
  std::string all;
  for (const char* name : {"skeletonize.h", "octree.h", "octree_graph.h", "working_points.h",
                           "neighbor_graph.h", "reeb_graph.h", "reeb_cleanup.h", "embedding.h"}) {
    std::ifstream in(std::string(OGSKEL_SOURCE_DIR "/core/include/ogskel/core/") + name);
    std::stringstream text;
    text << in.rdbuf();
    all += text.str();
  }
  return all;
}

// The paths of the fields of `struct NAME { ... };` in the core's headers, in
// order, descending into fields whose type is another struct of the headers
// ("reeb.slab_width"). A field is `TYPE NAME;` or `TYPE NAME = DEFAULT;` on
// one line (no std::regex: GCC 12 warns inside it under -fsanitize, and
// -Werror).
std::vector<std::string> HeaderFieldPaths(const std::string& all, const std::string& name,
                                          const std::string& prefix) {
  const std::size_t begin = all.find("struct " + name + " {");
  EXPECT_NE(begin, std::string::npos) << "no struct " << name << " in the core's headers";
  if (begin == std::string::npos) return {};
  const std::size_t end = all.find("\n};", begin);
  std::vector<std::string> paths;
  std::istringstream body(all.substr(begin, end - begin));
  std::string line;
  std::getline(body, line);  // the struct line
  while (std::getline(body, line)) {
    if (line.find("//") != std::string::npos) line = line.substr(0, line.find("//"));
    if (line.find("enum") != std::string::npos || line.find('(') != std::string::npos) continue;
    const std::size_t semi = line.find(';');
    if (semi == std::string::npos) continue;
    std::istringstream words(line.substr(0, std::min(semi, line.find('='))));
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.size() != 2) continue;
    const std::string& field = w[1];
    const bool identifier =
        !field.empty() && field.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
    if (!identifier) continue;
    if (all.find("struct " + w[0] + " {") != std::string::npos) {
      for (std::string& sub : HeaderFieldPaths(all, w[0], prefix + field + ".")) paths.push_back(std::move(sub));
    } else {
      paths.push_back(prefix + field);
    }
  }
  return paths;
}

TEST(OptionTable, HasEveryFieldOfSkeletonizeOptionsInOrder) {
  const std::vector<std::string> fields = HeaderFieldPaths(ReadCoreHeaders(), "SkeletonizeOptions", "");
  std::vector<std::string> table;
  for (const OptionInfo& info : OptionTable()) {
    table.emplace_back(info.path);
    std::string flat(info.path);
    std::replace(flat.begin(), flat.end(), '.', '_');
    EXPECT_EQ(info.name, flat) << "the flat name of " << info.path;
  }
  EXPECT_EQ(table, fields)
      << "client/options/src/option_table.cpp must list every field of SkeletonizeOptions and of "
         "its stage structs (core/include/ogskel/core/*.h), in declaration order: add, rename or "
         "remove the entry, and the JobOptions field in proto/ogskel/v1/skeletonizer.proto";
  // The parse of the headers and the compiler agree on the counts.
  const std::size_t count = FieldCount<SkeletonizeOptions>() - 10 + FieldCount<OctreeOptions>() +
                            FieldCount<GraphOptions>() + FieldCount<SamplingOptions>() +
                            FieldCount<NeighborGraphOptions>() + FieldCount<ReebGraphOptions>() +
                            FieldCount<KissOptions>() + FieldCount<LoopOptions>() +
                            FieldCount<BridgeOptions>() + FieldCount<SpurOptions>() +
                            FieldCount<EmbeddingOptions>();
  EXPECT_EQ(count, OptionTable().size()) << "the structs have " << count << " fields, the table "
                                         << OptionTable().size();
}

// A valid value other than the default, for every option.
std::string OtherValue(const OptionInfo& info) {
  const std::string d = FormatValue(info, SkeletonizeOptions{});
  switch (info.type) {
    case OptionType::kBool: return d == "true" ? "false" : "true";
    case OptionType::kUint32:
    case OptionType::kInt: return d == "0" ? "1" : std::to_string(std::stoll(d) - 1);
    case OptionType::kDouble: {
      const double v = std::stod(d);
      return FormatValue(info, [&] {
        SkeletonizeOptions o;
        EXPECT_TRUE(SetValue(info, v == 0 ? 0.5 : 0.8 * v, &o).ok());
        return o;
      }());
    }
  }
  return d;
}

TEST(OptionTable, EveryEntryReadsAndWritesItsOwnField) {
  for (const OptionInfo& info : OptionTable()) {
    SkeletonizeOptions o;
    EXPECT_TRUE(IsDefault(info, o)) << info.name;
    const std::string text = OtherValue(info);
    ASSERT_TRUE(SetFromText(info, text, &o).ok()) << info.name;
    EXPECT_EQ(FormatValue(info, o), text) << info.name;
    EXPECT_FALSE(IsDefault(info, o)) << info.name;
    EXPECT_TRUE(ValidateOptions(o).ok()) << info.name << " = " << text << ": " << ValidateOptions(o);
    // Only this field changed.
    for (const OptionInfo& other : OptionTable()) {
      if (&other != &info) {
        EXPECT_TRUE(IsDefault(other, o)) << info.name << " changed " << other.name;
      }
    }
  }
}

TEST(OptionTable, TypesAreChecked) {
  SkeletonizeOptions o;
  const OptionInfo* k = FindOption("octree-max-points-per-leaf");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k, FindOption("octree_max_points_per_leaf"));
  EXPECT_EQ(k, FindOption("octree.max_points_per_leaf"));
  EXPECT_EQ(FindOption("no_such_option"), nullptr);
  EXPECT_THAT(Msg(SetFromText(*k, "abc", &o)), HasSubstr("expected a whole number"));
  EXPECT_THAT(Msg(SetFromText(*k, "-1", &o)), HasSubstr("does not fit"));
  EXPECT_THAT(Msg(SetValue(*k, 2.5, &o)), HasSubstr("whole number"));
  EXPECT_TRUE(SetValue(*k, 64.0, &o).ok());
  EXPECT_EQ(o.octree.max_points_per_leaf, 64u);
  const OptionInfo* raw = FindOption("raw");
  EXPECT_THAT(Msg(SetFromText(*raw, "yes", &o)), HasSubstr("true or false"));
  EXPECT_THAT(Msg(SetValue(*raw, std::int64_t{1}, &o)), HasSubstr("true or false"));
  const OptionInfo* slab = FindOption("reeb_slab_width");
  EXPECT_THAT(Msg(SetFromText(*slab, "nan", &o)), HasSubstr("expected a number"));
  ASSERT_TRUE(SetFromText(*slab, "4.5", &o).ok());
  EXPECT_EQ(o.reeb.slab_width, 4.5);
}

TEST(OptionTable, ValidationNamesTheOptionTheWayTheCallerDoes) {
  SkeletonizeOptions o;
  o.reeb.slab_width = 0.1;
  absl::Status s = ValidateNamed(o, [](const OptionInfo& info) { return FlagName(info); });
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Msg(s), "--reeb-slab-width: reeb.slab_width must be in [1, 100], got 0.1");
  o = {};
  o.spurs.min_reach = -1;
  s = ValidateNamed(o, [](const OptionInfo& info) { return std::string(info.name) + "!"; });
  EXPECT_THAT(Msg(s), ::testing::StartsWith("spurs_min_reach!: spurs.min_reach must"));
  EXPECT_TRUE(ValidateNamed({}, [](const OptionInfo&) { return std::string(); }).ok());
}

#ifdef OGSKEL_TEST_PROTO
using google::protobuf::FieldDescriptor;

TEST(OptionTableProto, EveryOptionIsAJobOptionsFieldAndNoFieldIsLeftOver) {
  const auto* descriptor = v1::JobOptions::descriptor();
  std::set<std::string> covered = {"client_job_id", "expected_points", "origin"};
  for (const OptionInfo& info : OptionTable()) {
    const FieldDescriptor* field = descriptor->FindFieldByName(std::string(ProtoFieldName(info)));
    ASSERT_NE(field, nullptr) << "JobOptions has no field " << ProtoFieldName(info)
                              << " for SkeletonizeOptions::" << info.name
                              << ": add it to proto/ogskel/v1/skeletonizer.proto";
    EXPECT_TRUE(field->has_presence()) << field->name() << " must be `optional` (unset = default)";
    const auto type = field->cpp_type();
    switch (info.type) {
      case OptionType::kBool: EXPECT_EQ(type, FieldDescriptor::CPPTYPE_BOOL) << info.name; break;
      case OptionType::kUint32: EXPECT_EQ(type, FieldDescriptor::CPPTYPE_UINT32) << info.name; break;
      case OptionType::kInt: EXPECT_EQ(type, FieldDescriptor::CPPTYPE_INT32) << info.name; break;
      case OptionType::kDouble: EXPECT_EQ(type, FieldDescriptor::CPPTYPE_DOUBLE) << info.name; break;
    }
    covered.insert(field->name());
  }
  for (int i = 0; i < descriptor->field_count(); ++i) {
    EXPECT_TRUE(covered.count(descriptor->field(i)->name()))
        << "JobOptions." << descriptor->field(i)->name() << " is no option of the table";
  }
}

TEST(OptionTableProto, EveryOptionCrossesTheWire) {
  for (const OptionInfo& info : OptionTable()) {
    SkeletonizeOptions o;
    ASSERT_TRUE(SetFromText(info, OtherValue(info), &o).ok());
    const v1::JobOptions message = v1::ToProtoOptions(o);
    EXPECT_EQ(message.ByteSizeLong() > 0, true) << info.name << " was not sent";
    absl::StatusOr<SkeletonizeOptions> back = v1::ToCoreOptions(message);
    ASSERT_TRUE(back.ok()) << info.name << ": " << back.status();
    for (const OptionInfo& other : OptionTable()) {
      EXPECT_EQ(FormatValue(other, *back), FormatValue(other, o)) << info.name << " / " << other.name;
    }
  }
  // Defaults send nothing; nothing sent means the defaults.
  EXPECT_EQ(v1::ToProtoOptions({}).ByteSizeLong(), 0u);
  absl::StatusOr<SkeletonizeOptions> d = v1::ToCoreOptions(v1::JobOptions{});
  ASSERT_TRUE(d.ok());
  for (const OptionInfo& info : OptionTable()) EXPECT_TRUE(IsDefault(info, *d)) << info.name;
}

TEST(OptionTableProto, OutOfRangeFieldsAreNamed) {
  v1::JobOptions message;
  message.set_reeb_slab_width(0.1);
  EXPECT_EQ(Msg(v1::ToCoreOptions(message).status()),
            "JobOptions.reeb_slab_width: reeb.slab_width must be in [1, 100], got 0.1");
  message = {};
  message.set_return_labels(true);
  message.set_octree_max_depth(99);
  EXPECT_THAT(Msg(v1::ToCoreOptions(message).status()),
              ::testing::StartsWith("JobOptions.octree_max_depth: octree.max_depth must be 1 .."));
  message = {};
  message.mutable_origin()->set_y(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(Msg(v1::ToCoreOptions(message).status()), HasSubstr("JobOptions.origin.y"));
}
#endif

}  // namespace
}  // namespace ogskel::options
