// Internal: a small strict JSON (RFC 8259) reader and writer helpers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace ogskel::io::internal {

struct JsonMember;

struct JsonValue {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0;
  std::string text;  // kString: the decoded string; kNumber: the literal as written
  std::vector<JsonValue> items;                            // kArray
  // kObject, in file order. Not std::pair<std::string, JsonValue>: a pair of
  // a still-incomplete type is undefined, and clang with libstdc++ rejects it.
  std::vector<JsonMember> members;

  // Member `key` of an object, or null.
  const JsonValue* Get(std::string_view key) const;
  // The number as an unsigned integer; false when it is not one (or too big).
  bool AsU64(std::uint64_t* v) const;
};

struct JsonMember {
  std::string key;
  JsonValue value;
};

std::string_view JsonTypeName(JsonValue::Type type);

// ParseJson parses exactly one JSON value (surrounded by optional whitespace).
// Strict: no comments, trailing commas, leading zeros, NaN, duplicate keys or
// control characters in strings; nesting is limited to 64 levels. Errors are
// InvalidArgument "line L column C: problem" (callers prefix the file name).
absl::StatusOr<JsonValue> ParseJson(std::string_view text);

void AppendJsonString(std::string* out, std::string_view s);
// Shortest round-trip text of v; `null` for NaN and infinities.
void AppendJsonNumber(std::string* out, double v);

}  // namespace ogskel::io::internal
