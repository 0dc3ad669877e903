#pragma once
// Internal to swarm_scenario: strict, typed reading of the scenario XML. Every failure throws a ScenarioError
// whose what() is one line, "<file>: <element path>: <problem> (<allowed>)", the way MuJoCo states the range
// and ARGoS nests the context. Nothing here recurses: element paths are built by walking up the parents, and
// tinyxml2 already refuses documents nested deeper than TINYXML2_MAX_ELEMENT_DEPTH.
#include <tinyxml2.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "scenario/scenario.hpp"

namespace swarm::scenario::detail {

using tinyxml2::XMLElement;

// A numeric interval, printed as the "allowed" part of an error: "[0, 1]", "(0, 60]".
struct RealRange {
  double min;
  double max;
  bool min_open = false;
  bool max_open = false;

  bool contains(double value) const;
  std::string describe() const;  // "a number in (0, 60]"
};

struct IntRange {
  std::uint64_t min;
  std::uint64_t max;

  bool contains(std::uint64_t value) const { return value >= min && value <= max; }
  std::string describe() const;  // "an integer in [1, 1000]"
};

// Pure strict parsers: the whole text must be one finite number (no "1.5abc", "nan", "inf", "1e999", "0x10").
// std::from_chars rather than strtod: it is locale-independent, so a German locale cannot turn "0.5" into an
// error. On failure they return the problem ("'1.5abc' is not a number"); on success std::nullopt.
std::optional<std::string> parse_real(std::string_view text, double& value);
std::optional<std::string> parse_unsigned(std::string_view text, std::uint64_t& value);

// `text` made safe for a one-line message: control characters replaced by '?', cut after `max_length` bytes.
std::string one_line(std::string_view text, std::size_t max_length);
// `text` made safe for a one-line message: quoted, control characters replaced, long values shortened.
std::string quoted(std::string_view text);
// 1000 -> "1000", 0.085 -> "0.085", 1e7 -> "10000000"; what the ranges and geometry errors print.
std::string format_number(double value);
// "/argos-configuration/arena/foot-bot[2]/body"; the [n] (1-based, XPath style) appears only when the parent
// has several children of that name. `attribute`, when given, is appended as "@name".
std::string element_path(const XMLElement& element, const char* attribute = nullptr);

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& where, const std::string& problem, const std::string& allowed = {}) const;
  [[noreturn]] void fail(const XMLElement& element, const std::string& problem, const std::string& allowed = {}) const;
  // Not an overload of fail(): a string literal would pick `const char* attribute` over `std::string problem`.
  [[noreturn]] void fail_attribute(const XMLElement& element, const char* attribute, const std::string& problem,
                                   const std::string& allowed = {}) const;

  // Structure. Unknown attributes and elements are errors that list the allowed ones.
  void allow_attributes(const XMLElement& element, std::initializer_list<const char*> names) const;
  void allow_children(const XMLElement& element, std::initializer_list<const char*> names) const;
  void allow_no_children(const XMLElement& element) const;
  // The child called `name`, or nullptr; a second one is an error.
  const XMLElement* optional_child(const XMLElement& parent, const char* name) const;
  const XMLElement& required_child(const XMLElement& parent, const char* name) const;

  // Attributes. A missing required attribute is an error that states what it should hold.
  const char* optional_text(const XMLElement& element, const char* name) const;
  std::string required_text(const XMLElement& element, const char* name, const std::string& allowed) const;
  double real(const XMLElement& element, const char* name, const RealRange& range, double fallback) const;
  double required_real(const XMLElement& element, const char* name, const RealRange& range) const;
  std::uint64_t integer(const XMLElement& element, const char* name, const IntRange& range,
                        std::uint64_t fallback) const;
  std::uint64_t required_integer(const XMLElement& element, const char* name, const IntRange& range) const;
  bool boolean(const XMLElement& element, const char* name, bool fallback) const;
  // "x,y,z": three finite numbers. `labels` names the components in messages, e.g. "x,y,z" or "yaw,pitch,roll".
  std::optional<Eigen::Vector3d> optional_vector3(const XMLElement& element, const char* name,
                                                  const char* labels) const;
  Eigen::Vector3d required_vector3(const XMLElement& element, const char* name, const char* labels) const;

 private:
  double parse_real_attribute(const XMLElement& element, const char* name, const char* text,
                              const RealRange& range) const;
  std::uint64_t parse_integer_attribute(const XMLElement& element, const char* name, const char* text,
                                        const IntRange& range) const;

  std::string file_;
};

}  // namespace swarm::scenario::detail
