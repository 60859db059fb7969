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

// The field names declared in `struct SkeletonizeOptions { ... };` of the
// core's header, in order.
std::vector<std::string> HeaderFieldNames() {
  std::ifstream in(OGSKEL_SOURCE_DIR "/core/include/ogskel/core/skeletonize.h");
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  const std::size_t begin = all.find("struct SkeletonizeOptions {");
  const std::size_t end = all.find("\n};", begin);
  EXPECT_NE(begin, std::string::npos) << "no struct SkeletonizeOptions in skeletonize.h";
  std::vector<std::string> names;
  std::istringstream body(all.substr(begin, end - begin));
  std::string line;
  std::getline(body, line);  // the struct line
  // A field is `TYPE NAME;` or `TYPE NAME = DEFAULT;` on one line (no
  // std::regex: GCC 12 warns inside it under -fsanitize, and -Werror).
  while (std::getline(body, line)) {
    if (line.find("//") != std::string::npos) line = line.substr(0, line.find("//"));
    if (line.find("enum") != std::string::npos || line.find('(') != std::string::npos) continue;
    const std::size_t semi = line.find(';');
    if (semi == std::string::npos) continue;
    std::istringstream words(line.substr(0, std::min(semi, line.find('='))));
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.size() != 2) continue;
    const std::string& name = w[1];
    const bool identifier =
        !name.empty() && name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
    if (identifier) names.push_back(name);
  }
  return names;
}

TEST(OptionTable, HasEveryFieldOfSkeletonizeOptionsInOrder) {
  const std::vector<std::string> fields = HeaderFieldNames();
  std::vector<std::string> table;
  for (const OptionInfo& info : OptionTable()) table.emplace_back(info.name);
  EXPECT_EQ(table, fields)
      << "client/options/src/option_table.cpp must list every field of SkeletonizeOptions "
         "(core/include/ogskel/core/skeletonize.h), in declaration order: add, rename or "
         "remove the entry, and the JobOptions field in proto/ogskel/v1/skeletonizer.proto";
  // The parse of the header and the compiler agree on the count.
  EXPECT_EQ(FieldCount<SkeletonizeOptions>(), OptionTable().size())
      << "SkeletonizeOptions has " << FieldCount<SkeletonizeOptions>() << " fields, the table "
      << OptionTable().size();
}

TEST(OptionTable, EveryEntryReadsAndWritesItsOwnField) {
  for (const OptionInfo& info : OptionTable()) {
    SkeletonizeOptions o;
    EXPECT_TRUE(IsDefault(info, o)) << info.name;
    std::string text;
    switch (info.type) {
      case OptionType::kBool: text = FormatValue(info, o) == "true" ? "false" : "true"; break;
      case OptionType::kUint32:
      case OptionType::kInt: text = FormatValue(info, o) == "7" ? "8" : "7"; break;
      case OptionType::kDouble: text = "0.375"; break;
      case OptionType::kEnum: text = std::string(info.choices.back()); break;
    }
    ASSERT_TRUE(SetFromText(info, text, &o).ok()) << info.name;
    EXPECT_EQ(FormatValue(info, o), text) << info.name;
    EXPECT_FALSE(IsDefault(info, o)) << info.name;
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
  const OptionInfo* k = FindOption("max-points-per-leaf");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k, FindOption("max_points_per_leaf"));
  EXPECT_EQ(FindOption("no_such_option"), nullptr);
  EXPECT_THAT(Msg(SetFromText(*k, "abc", &o)), HasSubstr("expected a whole number"));
  EXPECT_THAT(Msg(SetFromText(*k, "-1", &o)), HasSubstr("does not fit"));
  EXPECT_THAT(Msg(SetValue(*k, 2.5, &o)), HasSubstr("whole number"));
  EXPECT_TRUE(SetValue(*k, 64.0, &o).ok());
  EXPECT_EQ(o.max_points_per_leaf, 64u);
  const OptionInfo* raw = FindOption("raw");
  EXPECT_THAT(Msg(SetFromText(*raw, "yes", &o)), HasSubstr("true or false"));
  EXPECT_THAT(Msg(SetValue(*raw, std::int64_t{1}, &o)), HasSubstr("true or false"));
  const OptionInfo* reduction = FindOption("reduction");
  EXPECT_THAT(Msg(SetFromText(*reduction, "slabs", &o)),
              HasSubstr("expected one of geodesic_slabs, ev_pairs"));
  ASSERT_TRUE(SetFromText(*reduction, "ev_pairs", &o).ok());
  EXPECT_EQ(o.reduction, SkeletonizeOptions::Reduction::kEVPairs);
  const OptionInfo* slab = FindOption("slab_width");
  EXPECT_THAT(Msg(SetFromText(*slab, "nan", &o)), HasSubstr("expected a number"));
}

TEST(OptionTable, ValidationNamesTheOptionTheWayTheCallerDoes) {
  SkeletonizeOptions o;
  o.slab_width = 0.1;
  absl::Status s = ValidateNamed(o, [](const OptionInfo& info) { return FlagName(info); });
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Msg(s), "--slab-width: slab_width must be in [0.25, 100], got 0.1");
  o = {};
  o.local_slab_width = -1;  // not taken for slab_width, whose name is its suffix
  s = ValidateNamed(o, [](const OptionInfo& info) { return std::string(info.name) + "!"; });
  EXPECT_THAT(Msg(s), ::testing::StartsWith("local_slab_width!: local_slab_width must"));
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
      case OptionType::kEnum:
        ASSERT_EQ(type, FieldDescriptor::CPPTYPE_ENUM) << info.name;
        EXPECT_EQ(field->enum_type()->value_count(), static_cast<int>(info.choices.size()) + 1);
        break;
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
    std::string text;
    switch (info.type) {
      case OptionType::kBool: text = FormatValue(info, o) == "true" ? "false" : "true"; break;
      case OptionType::kUint32:
      case OptionType::kInt: text = "9"; break;
      case OptionType::kDouble: text = "0.5"; break;
      case OptionType::kEnum: text = std::string(info.choices.back()); break;
    }
    ASSERT_TRUE(SetFromText(info, text, &o).ok());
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
  message.set_slab_width(0.1);
  EXPECT_EQ(Msg(v1::ToCoreOptions(message).status()),
            "JobOptions.slab_width: slab_width must be in [0.25, 100], got 0.1");
  message = {};
  message.set_return_labels(true);
  message.set_max_depth(99);
  EXPECT_THAT(Msg(v1::ToCoreOptions(message).status()),
              ::testing::StartsWith("JobOptions.max_depth: max_depth must be 1 .."));
  message = {};
  message.mutable_origin()->set_y(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(Msg(v1::ToCoreOptions(message).status()), HasSubstr("JobOptions.origin.y"));
}
#endif

}  // namespace
}  // namespace ogskel::options
