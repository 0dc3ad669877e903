#include "scenario/xml_reader.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>
#include <vector>

namespace swarm::scenario::detail {
namespace {

// Longest piece of user text (a value, a name) copied into a message; beyond it the line stops being readable.
constexpr std::size_t kMaxQuoted = 48;
// A path is shown whole up to PATH_MAX: the user must recognise the file.
constexpr std::size_t kMaxFileName = 4096;

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

}  // namespace

// Control characters become '?', so a message stays on one line whatever the file contains.
std::string one_line(std::string_view text, std::size_t max_length) {
  bool shortened = false;
  if (text.size() > max_length) {
    std::size_t cut = max_length;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // keep UTF-8 whole
    text = text.substr(0, cut);
    shortened = true;
  }
  std::string out;
  out.reserve(text.size() + 3);
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    out += (byte < 0x20 || byte == 0x7F) ? '?' : c;
  }
  if (shortened) out += "...";
  return out;
}

namespace {

std::string join(std::initializer_list<const char*> names) {
  std::string out;
  for (const char* name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

bool contains_name(std::initializer_list<const char*> names, const char* name) {
  for (const char* candidate : names) {
    if (std::strcmp(candidate, name) == 0) return true;
  }
  return false;
}

std::string element_step(const XMLElement& element) {
  std::string step = one_line(element.Name(), kMaxQuoted);
  int index = 1;
  for (const XMLElement* s = element.PreviousSiblingElement(element.Name()); s != nullptr;
       s = s->PreviousSiblingElement(element.Name())) {
    ++index;
  }
  if (index > 1 || element.NextSiblingElement(element.Name()) != nullptr) {
    step += "[" + std::to_string(index) + "]";
  }
  return step;
}

}  // namespace

bool RealRange::contains(double value) const {
  const bool above_min = min_open ? value > min : value >= min;
  const bool below_max = max_open ? value < max : value <= max;
  return above_min && below_max;
}

std::string RealRange::describe() const {
  return std::string("a number in ") + (min_open ? "(" : "[") + format_number(min) + ", " + format_number(max) +
         (max_open ? ")" : "]");
}

std::string IntRange::describe() const {
  return "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
}

std::optional<std::string> parse_real(std::string_view text, double& value) {
  const std::string_view original = text;
  text = trim(text);
  if (text.empty()) return std::string("empty value");
  // from_chars takes no '+', which ARGoS's stream parsing does; '-' it handles itself.
  if (text.front() == '+' && text.size() > 1 && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  double parsed = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (error == std::errc::result_out_of_range) {
    return quoted(original) + " is out of range of a double";
  }
  if (error != std::errc() || end != text.data() + text.size()) {
    return quoted(original) + " is not a number";
  }
  if (!std::isfinite(parsed)) return quoted(original) + " is not a finite number";
  value = parsed;
  return std::nullopt;
}

std::optional<std::string> parse_unsigned(std::string_view text, std::uint64_t& value) {
  const std::string_view original = text;
  text = trim(text);
  if (text.empty()) return std::string("empty value");
  if (text.front() == '+' && text.size() > 1 && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  if (text.front() == '-') return quoted(original) + " is negative";
  std::uint64_t parsed = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (error == std::errc::result_out_of_range) return quoted(original) + " is out of range";
  if (error != std::errc() || end != text.data() + text.size()) {
    return quoted(original) + " is not an integer";
  }
  value = parsed;
  return std::nullopt;
}

std::string quoted(std::string_view text) {
  return "'" + one_line(text, kMaxQuoted) + "'";
}

std::string format_number(double value) {
  char buffer[64];
  const bool integral = std::abs(value) < 1e15 && value == std::floor(value);
  const auto result = integral ? std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed)
                               : std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string element_path(const XMLElement& element, const char* attribute) {
  std::vector<std::string> steps;
  for (const XMLElement* e = &element; e != nullptr; e = e->Parent() ? e->Parent()->ToElement() : nullptr) {
    steps.push_back(element_step(*e));
  }
  std::string path;
  for (auto it = steps.rbegin(); it != steps.rend(); ++it) path += "/" + *it;
  if (attribute != nullptr) path += "@" + one_line(attribute, kMaxQuoted);
  return path;
}

void Reader::fail(const std::string& where, const std::string& problem, const std::string& allowed) const {
  std::string message = one_line(file_, kMaxFileName) + ": " + where + ": " + problem;
  if (!allowed.empty()) message += " (" + allowed + ")";
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';  // the contract is one line, whatever slipped through
  }
  throw ScenarioError(message);
}

void Reader::fail(const XMLElement& element, const std::string& problem, const std::string& allowed) const {
  fail(element_path(element), problem, allowed);
}

void Reader::fail_attribute(const XMLElement& element, const char* attribute, const std::string& problem,
                            const std::string& allowed) const {
  fail(element_path(element, attribute), problem, allowed);
}

void Reader::allow_attributes(const XMLElement& element, std::initializer_list<const char*> names) const {
  for (const tinyxml2::XMLAttribute* a = element.FirstAttribute(); a != nullptr; a = a->Next()) {
    if (!contains_name(names, a->Name())) {
      fail_attribute(
          element, a->Name(), "unknown attribute " + quoted(a->Name()),
          names.size() == 0 ? "<" + std::string(element.Name()) + "> takes no attributes" : "one of: " + join(names));
    }
  }
}

void Reader::allow_children(const XMLElement& element, std::initializer_list<const char*> names) const {
  for (const XMLElement* child = element.FirstChildElement(); child != nullptr; child = child->NextSiblingElement()) {
    if (!contains_name(names, child->Name())) {
      fail(*child, "unknown element " + quoted(child->Name()) + " in <" + element.Name() + ">",
           names.size() == 0 ? "<" + std::string(element.Name()) + "> takes no child elements"
                             : "one of: " + join(names));
    }
  }
}

void Reader::allow_no_children(const XMLElement& element) const {
  allow_children(element, {});
}

const XMLElement* Reader::optional_child(const XMLElement& parent, const char* name) const {
  const XMLElement* child = parent.FirstChildElement(name);
  if (child != nullptr) {
    if (const XMLElement* second = child->NextSiblingElement(name)) {
      fail(*second, "duplicate element <" + std::string(name) + ">",
           "at most one per <" + std::string(parent.Name()) + ">");
    }
  }
  return child;
}

const XMLElement& Reader::required_child(const XMLElement& parent, const char* name) const {
  const XMLElement* child = optional_child(parent, name);
  if (child == nullptr) {
    fail(element_path(parent) + "/" + name, "missing required element <" + std::string(name) + ">",
         "exactly one per <" + std::string(parent.Name()) + ">");
  }
  return *child;
}

const char* Reader::optional_text(const XMLElement& element, const char* name) const {
  return element.Attribute(name);
}

std::string Reader::required_text(const XMLElement& element, const char* name, const std::string& allowed) const {
  const char* text = element.Attribute(name);
  if (text == nullptr) fail_attribute(element, name, "missing required attribute '" + std::string(name) + "'", allowed);
  return text;
}

double Reader::parse_real_attribute(const XMLElement& element, const char* name, const char* text,
                                    const RealRange& range) const {
  double value = 0.0;
  if (auto problem = parse_real(text, value)) fail_attribute(element, name, *problem, range.describe());
  if (!range.contains(value)) fail_attribute(element, name, quoted(text) + " is out of range", range.describe());
  return value;
}

std::uint64_t Reader::parse_integer_attribute(const XMLElement& element, const char* name, const char* text,
                                              const IntRange& range) const {
  std::uint64_t value = 0;
  if (auto problem = parse_unsigned(text, value)) fail_attribute(element, name, *problem, range.describe());
  if (!range.contains(value)) fail_attribute(element, name, quoted(text) + " is out of range", range.describe());
  return value;
}

double Reader::real(const XMLElement& element, const char* name, const RealRange& range, double fallback) const {
  const char* text = element.Attribute(name);
  return text == nullptr ? fallback : parse_real_attribute(element, name, text, range);
}

double Reader::required_real(const XMLElement& element, const char* name, const RealRange& range) const {
  const std::string text = required_text(element, name, range.describe());
  return parse_real_attribute(element, name, text.c_str(), range);
}

std::uint64_t Reader::integer(const XMLElement& element, const char* name, const IntRange& range,
                              std::uint64_t fallback) const {
  const char* text = element.Attribute(name);
  return text == nullptr ? fallback : parse_integer_attribute(element, name, text, range);
}

std::uint64_t Reader::required_integer(const XMLElement& element, const char* name, const IntRange& range) const {
  const std::string text = required_text(element, name, range.describe());
  return parse_integer_attribute(element, name, text.c_str(), range);
}

bool Reader::boolean(const XMLElement& element, const char* name, bool fallback) const {
  const char* text = element.Attribute(name);
  if (text == nullptr) return fallback;
  const std::string_view value = trim(text);
  if (value == "true") return true;
  if (value == "false") return false;
  fail_attribute(element, name, quoted(text) + " is not a boolean", "true or false");
}

std::optional<Eigen::Vector3d> Reader::optional_vector3(const XMLElement& element, const char* name,
                                                        const char* labels) const {
  const char* text = element.Attribute(name);
  if (text == nullptr) return std::nullopt;
  const std::string allowed = std::string("3 comma-separated numbers ") + labels;
  const std::string_view all(text);
  std::vector<std::string_view> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = all.find(',', begin);
    parts.push_back(all.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin));
    if (comma == std::string_view::npos || parts.size() > 3) break;
    begin = comma + 1;
  }
  if (parts.size() != 3) {
    fail_attribute(element, name,
                   quoted(text) + (parts.size() > 3 ? " has more than 3 components"
                                                    : " has " + std::to_string(parts.size()) + " component" +
                                                          (parts.size() == 1 ? "" : "s")),
                   allowed);
  }
  const std::string_view label_list(labels);
  Eigen::Vector3d value;
  std::size_t label_begin = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t label_end = label_list.find(',', label_begin);
    const std::string_view label = label_list.substr(label_begin, label_end - label_begin);
    label_begin = label_end + 1;
    if (auto problem = parse_real(parts[static_cast<std::size_t>(i)], value[i])) {
      fail_attribute(element, name, quoted(text) + ": " + std::string(label) + " " + *problem, allowed);
    }
  }
  return value;
}

Eigen::Vector3d Reader::required_vector3(const XMLElement& element, const char* name, const char* labels) const {
  auto value = optional_vector3(element, name, labels);
  if (!value) {
    fail_attribute(element, name, "missing required attribute '" + std::string(name) + "'",
                   std::string("3 comma-separated numbers ") + labels);
  }
  return *value;
}

}  // namespace swarm::scenario::detail
