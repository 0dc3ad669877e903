// Fuzzing scenario/scenario.cpp through parse_scenario(): hostile and broken .argos text must either load into
// a fully valid Scenario or raise one ScenarioError whose what() is a single line starting with the file name.
// Any other exception, a crash or a hang is a bug of the loader.
//
// Two parts:
//  - tests/scenario/fuzz_corpus/*.argos, hand-written nasty cases: ok_*.argos must load, bad_*.argos must be
//    refused with the one-line error;
//  - a deterministic mutation fuzzer over experiments/thesis.argos and the corpus (byte flips, deletions,
//    duplications, truncations, attribute values swapped with "nan", "1e999", "-1", "", huge and very long
//    values, element and attribute names swapped, deep nesting, binary garbage), plus generated garbage.
//    Iteration i draws from its own generator seeded by (kSeed, i), so any iteration replays alone.
//
// Environment, for fuzzing longer by hand (CI uses the defaults):
//   SWARM_FUZZ_ITERATIONS=N   run N iterations (default kDefaultIterations)
//   SWARM_FUZZ_SEED=S         another seed (default kSeed)
//   SWARM_FUZZ_ITERATION=I    replay iteration I only; its input is written to the temp directory
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "scenario/scenario.hpp"

namespace swarm::scenario {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kSeed = 0x5CE4A210F0220001ULL;
constexpr std::uint64_t kDefaultIterations = 20000;
// A single parse of a few kB must take milliseconds; this only catches a hang, on a loaded CI machine.
constexpr std::chrono::seconds kHangTimeout{20};
constexpr const char* kName = "fuzz.argos";

const std::string kCorpusDir = std::string(SWARM_SOURCE_DIR) + "/tests/scenario/fuzz_corpus";
const std::string kThesis = std::string(SWARM_SOURCE_DIR) + "/experiments/thesis.argos";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::uint64_t env_u64(const char* name, std::uint64_t fallback) {
  const char* text = std::getenv(name);
  return text == nullptr ? fallback : std::strtoull(text, nullptr, 0);
}

// splitmix64: fully specified, so an iteration is the same input on every machine and standard library (the
// std:: distributions are not specified that tightly).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // [0, n), n > 0.
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  bool one_in(std::size_t n) { return below(n) == 0; }
  template <class T, std::size_t N>
  const T& pick(const T (&items)[N]) { return items[below(N)]; }
  template <class T>
  const T& pick(const std::vector<T>& items) { return items[below(items.size())]; }

 private:
  std::uint64_t state_;
};

// ---- the contract ---------------------------------------------------------------------------------------------

bool valid_robot_id(const std::string& id) {
  if (id.empty() || id.size() > 15) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// What scenario.hpp promises of a loaded Scenario. An empty string when it holds, else the first broken promise.
std::string broken_promise(const Scenario& s) {
  const double pi = 3.14159265358979323846;
  const ExperimentDef& e = s.experiment;
  if (!(std::isfinite(e.length) && e.length >= 0 && e.length <= 1e7)) return "experiment.length out of range";
  if (e.ticks_per_second < 1 || e.ticks_per_second > 1000) return "ticks_per_second out of range";
  if (s.controllers.empty()) return "no controller";
  std::set<std::string> controller_ids;
  for (const ControllerDef& c : s.controllers) {
    if (c.id.empty() || !controller_ids.insert(c.id).second) return "controller id empty or duplicate: " + c.id;
    if (c.name.empty()) return "controller without a name";
    // Values reach error messages and agents' command lines verbatim: one line, and argv-sized.
    for (const auto& [name, value] : c.params) {
      if (value.size() > 1024) return "parameter " + name + " longer than 1024 characters";
      for (char ch : value) {
        const auto byte = static_cast<unsigned char>(ch);
        if ((byte < 0x20 && ch != '\t') || byte == 0x7F) return "control character in parameter " + name;
      }
    }
  }
  const ArenaDef& a = s.arena;
  if (!finite(a.size) || (a.size.array() <= 0).any() || (a.size.array() > 10000).any()) return "arena size";
  if (!finite(a.center)) return "arena center not finite";
  for (const BoxDef& b : a.boxes) {
    if (!finite(b.position) || !finite(b.size) || !std::isfinite(b.yaw)) return "box " + b.id + " not finite";
    if ((b.size.array() <= 0).any()) return "box " + b.id + " size";
  }
  if (s.robots.empty()) return "no robot";
  std::set<std::string> robot_ids;
  for (const RobotDef& r : s.robots) {
    if (!valid_robot_id(r.id)) return "invalid robot id '" + r.id + "'";
    if (!robot_ids.insert(r.id).second) return "duplicate robot id " + r.id;
    if (!finite(r.position)) return r.id + ": position not finite";
    if (!std::isfinite(r.yaw) || r.yaw < -pi || r.yaw > pi) return r.id + ": yaw not finite or outside [-pi, pi]";
    if (!(r.rab_range > 0 && r.rab_range <= 100)) return r.id + ": rab_range out of range";
    if (s.find_controller(r.controller) == nullptr) return r.id + ": unknown controller " + r.controller;
    if (r.kind == RobotKind::FootBot && r.position.z() != 0) return r.id + ": foot-bot off the floor";
    if (r.kind == RobotKind::EyeBot && r.position.z() < 0) return r.id + ": eye-bot below the floor";
  }
  if (s.find_robot(s.robots.front().id) == nullptr) return "find_robot";
  const RabMediumDef& m = s.rab;
  if (!(m.noise_std_dev >= 0 && m.noise_std_dev <= 1)) return "rab noise_std_dev";
  if (!(m.packet_drop_prob >= 0 && m.packet_drop_prob <= 1)) return "rab packet_drop_prob";
  if (s.physics.iterations < 1 || s.physics.iterations > 100) return "physics iterations";
  const CosimDef& c = s.cosim;
  if (!(c.tick_deadline > 0 && c.tick_deadline <= 60)) return "tick_deadline";
  if (!(c.liveliness_timeout > 0 && c.liveliness_timeout <= 60)) return "liveliness_timeout";
  if (!(c.reading_spread >= 0 && c.reading_spread <= 0.9)) return "reading_spread";
  if (c.log_every < 1 || c.log_every > 100000) return "log_every";
  return {};
}

struct Outcome {
  bool loaded = false;
  std::string violation;  // empty when the contract held
  std::string message;    // the ScenarioError, when refused
};

// Loads `text`; a contract violation is reported in Outcome::violation, never thrown.
Outcome try_parse(const std::string& text, const std::string& name) {
  Outcome outcome;
  try {
    const Scenario s = parse_scenario(text, name);
    outcome.loaded = true;
    outcome.violation = broken_promise(s);
    if (!outcome.violation.empty()) outcome.violation = "loaded, but " + outcome.violation;
  } catch (const ScenarioError& error) {
    outcome.message = error.what();
    if (outcome.message.find_first_of("\n\r") != std::string::npos) {
      outcome.violation = "ScenarioError spans several lines";
    } else if (outcome.message.rfind(name + ": ", 0) != 0) {
      outcome.violation = "ScenarioError does not start with '" + name + ": '";
    } else if (outcome.message.size() > 8192) {
      outcome.violation = "ScenarioError of " + std::to_string(outcome.message.size()) + " bytes";
    }
  } catch (const std::exception& error) {
    outcome.violation = std::string("exception other than ScenarioError: ") + error.what();
  } catch (...) {
    outcome.violation = "non-std exception";
  }
  return outcome;
}

// ---- crash and hang reporting ---------------------------------------------------------------------------------
// A crash or a hang kills the test process; these say which iteration to replay (SWARM_FUZZ_ITERATION=N).

volatile std::sig_atomic_t current_iteration = -1;

void write_number(int fd, long value) {
  char digits[24];
  int n = 0;
  if (value < 0) {
    (void)!::write(fd, "-", 1);
    value = -value;
  }
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value > 0 && n < 24);
  while (n > 0) (void)!::write(fd, &digits[--n], 1);
}

extern "C" void on_crash(int signo) {
  const char* a = "\nscenario fuzz: signal ";
  (void)!::write(STDERR_FILENO, a, std::strlen(a));
  write_number(STDERR_FILENO, signo);
  const char* b = " in iteration ";
  (void)!::write(STDERR_FILENO, b, std::strlen(b));
  write_number(STDERR_FILENO, current_iteration);
  const char* c = "; replay it with SWARM_FUZZ_ITERATION=<that number>\n";
  (void)!::write(STDERR_FILENO, c, std::strlen(c));
  std::signal(signo, SIG_DFL);
  std::raise(signo);
}

class CrashReporter {
 public:
  CrashReporter() {
    for (int signo : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) previous_.push_back(std::signal(signo, on_crash));
  }
  ~CrashReporter() {
    int i = 0;
    for (int signo : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(signo, previous_[i++]);
  }

 private:
  std::vector<void (*)(int)> previous_;
};

// Aborts the process, naming the iteration and saving its input, when one parse takes longer than kHangTimeout.
class HangWatchdog {
 public:
  HangWatchdog() : thread_([this] { watch(); }) {}
  ~HangWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  void begin(std::uint64_t iteration, const std::string* input) {
    std::lock_guard<std::mutex> lock(mutex_);
    iteration_ = iteration;
    input_ = input;
    ++generation_;
    changed_.notify_all();
  }

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      const std::uint64_t generation = generation_;
      if (changed_.wait_for(lock, kHangTimeout, [&] { return done_ || generation_ != generation; })) continue;
      if (input_ == nullptr) continue;
      const std::string path = (fs::temp_directory_path() / "scenario_fuzz_hang.argos").string();
      std::ofstream(path, std::ios::binary) << *input_;
      std::fprintf(stderr, "scenario fuzz: iteration %llu did not finish within %lld s; input saved to %s\n",
                   static_cast<unsigned long long>(iteration_), static_cast<long long>(kHangTimeout.count()),
                   path.c_str());
      std::abort();
    }
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t generation_ = 0;
  std::uint64_t iteration_ = 0;
  const std::string* input_ = nullptr;
  bool done_ = false;
  std::thread thread_;
};

// ---- the corpus -----------------------------------------------------------------------------------------------

std::vector<fs::path> corpus_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kCorpusDir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".argos") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ScenarioFuzzCorpus, EveryCaseLoadsOrIsRefusedOnOneLine) {
  const std::vector<fs::path> files = corpus_files();
  ASSERT_GE(files.size(), 20u) << kCorpusDir;
  for (const fs::path& file : files) {
    const std::string stem = file.stem().string();
    const bool must_load = stem.rfind("ok_", 0) == 0;
    ASSERT_TRUE(must_load || stem.rfind("bad_", 0) == 0) << file << ": corpus files are named ok_* or bad_*";
    const std::string name = file.filename().string();
    const auto started = std::chrono::steady_clock::now();
    const Outcome outcome = try_parse(read_file(file.string()), name);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    EXPECT_TRUE(outcome.violation.empty()) << name << ": " << outcome.violation << "\n  " << outcome.message;
    EXPECT_EQ(outcome.loaded, must_load) << name << (outcome.loaded ? ": loaded" : ": " + outcome.message);
    EXPECT_LT(seconds, 5.0) << name << " took " << seconds << " s";
  }
}

// The path-based entry point refuses the same files the same way (it adds the size and regular-file checks).
TEST(ScenarioFuzzCorpus, LoadScenarioAgreesWithParseScenario) {
  for (const fs::path& file : corpus_files()) {
    const bool must_load = file.stem().string().rfind("ok_", 0) == 0;
    try {
      load_scenario(file.string());
      EXPECT_TRUE(must_load) << file;
    } catch (const ScenarioError& error) {
      EXPECT_FALSE(must_load) << file << ": " << error.what();
      const std::string message = error.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    }
  }
}

// ---- hostile files too big to check in ------------------------------------------------------------------------
// Each would have kept every process that loads it busy for minutes or hours before the loader had its limits.

std::string scenario_with(const std::string& controllers, const std::string& arena_attributes,
                          const std::string& arena) {
  return "<argos-configuration><framework><experiment length=\"10\"/></framework><controllers>" + controllers +
         "</controllers><arena " + arena_attributes + ">" + arena + "</arena></argos-configuration>";
}

void expect_refused_quickly(const std::string& text, const std::string& expected) {
  const auto started = std::chrono::steady_clock::now();
  const Outcome outcome = try_parse(text, kName);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_TRUE(outcome.violation.empty()) << outcome.violation;
  ASSERT_FALSE(outcome.loaded);
  EXPECT_NE(outcome.message.find(expected), std::string::npos) << outcome.message;
  EXPECT_LT(outcome.message.size(), 1024u) << outcome.message;
  EXPECT_LT(seconds, 10.0) << outcome.message;
}

const std::string kController = "<spring_damper_line id=\"sdl\"/>";
const std::string kFootBot = "<foot-bot id=\"fb0\"><body position=\"0,0,0\"/><controller config=\"sdl\"/></foot-bot>";

// tinyxml2 compares every attribute with the earlier ones of its element: 100k of them took 30 s.
TEST(ScenarioFuzzHostile, ThousandsOfAttributesOnOneElement) {
  std::string attributes;
  for (int i = 0; i < 100000; ++i) attributes += " a" + std::to_string(i) + "=\"\"";
  expect_refused_quickly(scenario_with("<spring_damper_line id=\"sdl\"><params" + attributes + "/></spring_damper_line>",
                                       "size=\"4,4,2\"", kFootBot),
                         "line 1: more than 100 attributes on one element");
}

// Every controller id was compared with the earlier ones: 50k controllers took 3 s, a 16 MB file 10 minutes.
TEST(ScenarioFuzzHostile, TensOfThousandsOfControllers) {
  std::string controllers;
  for (int i = 0; i < 50000; ++i) controllers += "<c id=\"c" + std::to_string(i) + "\"/>";
  expect_refused_quickly(scenario_with(controllers, "size=\"4,4,2\"", kFootBot),
                         "/argos-configuration/controllers/c[1001]: too many controllers");
}

// 10000 robots drawn over a 10 km arena whose 1000 boxes leave one 200 m x 200 m hole: every robot fits within
// max_trials, after a few thousand draws each tested against every box, which took about 5 minutes. The loader's
// budget is a count of box tests (scenario.hpp), so the test checks the count the loader stopped at, not a clock.
TEST(ScenarioFuzzHostile, PlacementThatWouldTakeMinutes) {
  std::string boxes;
  for (int i = 0; i < 996; ++i) {
    boxes += "<box id=\"s" + std::to_string(i) + "\" size=\"0.1,0.1,0.1\"><body position=\"" +
             std::to_string(4000 + (i % 30)) + "," + std::to_string(4000 + i / 30) + ",0\"/></box>";
  }
  boxes += "<box id=\"n\" size=\"10000,4900,1\"><body position=\"0,2550,0\"/></box>"
           "<box id=\"s\" size=\"10000,4900,1\"><body position=\"0,-2550,0\"/></box>"
           "<box id=\"e\" size=\"4900,200,1\"><body position=\"2550,0,0\"/></box>"
           "<box id=\"w\" size=\"4900,200,1\"><body position=\"-2550,0,0\"/></box>";
  const std::string distribute =
      "<distribute><position method=\"uniform\" min=\"-4999,-4999,0\" max=\"4999,4999,0\"/>"
      "<orientation method=\"constant\" values=\"0,0,0\"/><entity quantity=\"10000\" max_trials=\"100000\">"
      "<foot-bot id=\"fb\"><controller config=\"sdl\"/></foot-bot></entity></distribute>";
  const std::uint64_t draws = kMaxPlacementWork / (1 + 1000);  // every draw tested against the arena and 1000 boxes
  const Outcome outcome = try_parse(scenario_with(kController, "size=\"10000,10000,2\"", boxes + distribute), kName);
  EXPECT_TRUE(outcome.violation.empty()) << outcome.violation;
  ASSERT_FALSE(outcome.loaded);
  EXPECT_NE(outcome.message.find("placement takes too long: budget of " + std::to_string(kMaxPlacementWork) +
                                 " box tests spent after " + std::to_string(draws) + " draws among 1000 boxes"),
            std::string::npos)
      << outcome.message;
}

TEST(ScenarioFuzzHostile, FileOverSixteenMegabytes) {
  std::string text = scenario_with(kController, "size=\"4,4,2\"", kFootBot);
  text.insert(text.size() - std::strlen("</argos-configuration>"), std::string((16u << 20) + 1 - text.size(), ' '));
  expect_refused_quickly(text, "fuzz.argos: /: file too large: 16777217 bytes");
}

TEST(ScenarioFuzzHostile, MegabyteValueIsShortenedInTheMessage) {
  expect_refused_quickly(scenario_with(kController, "size=\"4,4," + std::string(1u << 20, '7') + "\"", kFootBot),
                         "is out of range of a double");
  expect_refused_quickly(scenario_with(kController, "size=\"4,4,2\"",
                                       "<foot-bot id=\"" + std::string(1u << 20, 'a') +
                                           "\"><body position=\"0,0,0\"/><controller config=\"sdl\"/></foot-bot>"),
                         "invalid robot id 'aaaa");
}

// ---- the mutation fuzzer --------------------------------------------------------------------------------------

// Values that attribute swaps put in: non-numbers, non-finite, out of every range, overflowing, empty, long.
const std::vector<std::string>& nasty_values() {
  static const std::vector<std::string> values = [] {
    std::vector<std::string> v = {
        "nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e999", "-1e999", "1e-999", "-1", "-0", "0", "", " ",
        "\t", "1e308", "-1e308", "1.7976931348623157e308", "-1.7976931348623157e308", "4.9e-324", "2.2e-308",
        "18446744073709551615", "18446744073709551616", "-9223372036854775809", "4294967296", "2147483648",
        "99999999999999999999999999999999999999", "0x10", "1e7", "10000", "100000", "1000000000", "1001",
        "1,2", "1,2,3,4", ",,", "1,,2", "nan,0,0", "0,nan,0", "0,0,inf", "1e308,1e308,0", "-1e308,-1e308,0",
        "1e308,0,0", "-1e308,0,0", "1.7976931348623157e308,0,0", "0,0,1e308", "360,0,0", "1e300,0,0",
        "true", "false", "TRUE", "1.5abc", "+", "+-1", "--1", "+1", " 1 ", "1 2", "&amp;", "&#10;", "&#0;",
        "&lt;x&gt;", "lockstep", "realtime", "uniform", "gaussian", "constant", "sdl", "ebc", "fb", "fb0",
        "eb0", "rab", "foot-bot", "eye-bot", "spring_damper_line", "0123456789abcdef", "0123456789abcdefg",
        "\xC3\xA9", "\xFF\xFE", "\xED\xA0\x80", "fb 0", "fb/0", "..", "a\nb", "a\rb"};
    v.push_back(std::string(300, '9'));
    v.push_back("0." + std::string(1000, '0') + "1");
    v.push_back("1" + std::string(400, '0'));
    v.push_back(std::string(5000, 'a'));
    v.push_back(std::string(100000, 'x'));
    v.push_back(std::string(2000, ','));
    return v;
  }();
  return values;
}

// Pieces of XML syntax that mutations insert.
const char* const kTokens[] = {"<", ">", "/>", "</", "<!--", "-->", "<![CDATA[", "]]>", "&", "&amp;", "&#0;",
                               "&#10;", "&#xFFFF;", "&#x110000;", "&#99999999999;", "&unknown;", "\"", "'", "=",
                               "<?xml version=\"1.0\"?>", "?>", "<!DOCTYPE a [<!ENTITY e \"eeeeeeee\">]>", "&e;",
                               "\xEF\xBB\xBF", "\xFF\xFE", "\xC0\x80", "\xED\xA0\x80", "\r\n", "\r", "\t", " ",
                               "<foot-bot id=\"fbX\"><body position=\"0,0,0\"/><controller config=\"sdl\"/></foot-bot>",
                               "<box id=\"b\" size=\"1,1,1\"><body position=\"0,0,0\"/></box>",
                               "<distribute/>", "<entity quantity=\"10000\" max_trials=\"100000\">", "</entity>",
                               "<cosimulation/>", "<arena size=\"1,1,1\">", "</arena>", "<argos-configuration>",
                               "</argos-configuration>"};

// Spans of attribute values (between the quotes) and of element and attribute names in `text`.
struct Spans {
  std::vector<std::pair<std::size_t, std::size_t>> values, element_names, attribute_names;
};

Spans find_spans(const std::string& text) {
  Spans spans;
  auto name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.';
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size()) {
      std::size_t begin = i + 1 + (text[i + 1] == '/' ? 1 : 0);
      std::size_t end = begin;
      while (end < text.size() && name_char(text[end])) ++end;
      if (end > begin) spans.element_names.emplace_back(begin, end - begin);
    } else if (text[i] == '=' && i + 1 < text.size() && (text[i + 1] == '"' || text[i + 1] == '\'')) {
      const char quote = text[i + 1];
      const std::size_t begin = i + 2;
      const std::size_t end = text.find(quote, begin);
      if (end != std::string::npos) spans.values.emplace_back(begin, end - begin);
      std::size_t name_end = i;
      std::size_t name_begin = name_end;
      while (name_begin > 0 && name_char(text[name_begin - 1])) --name_begin;
      if (name_end > name_begin) spans.attribute_names.emplace_back(name_begin, name_end - name_begin);
    }
  }
  return spans;
}

// One random edit of `text`. Each returns the name of what it did, for the failure report.
std::string mutate_once(std::string& text, Rng& rng) {
  const std::size_t size = text.size();
  auto position = [&] { return size == 0 ? 0 : rng.below(size + 1); };
  auto length = [&] { return rng.one_in(8) ? rng.below(std::max<std::size_t>(size, 1)) + 1 : rng.below(64) + 1; };
  switch (rng.below(13)) {
    case 0: {  // flip one bit
      if (size == 0) return "none";
      text[rng.below(size)] ^= static_cast<char>(1u << rng.below(8));
      return "bit flip";
    }
    case 1: {  // overwrite one byte with any byte, NUL and 0x80-0xFF included
      if (size == 0) return "none";
      text[rng.below(size)] = static_cast<char>(rng.below(256));
      return "byte overwrite";
    }
    case 2: {  // delete a range
      const std::size_t at = position();
      text.erase(at, length());
      return "deletion";
    }
    case 3: {  // duplicate a range somewhere else
      const std::size_t at = position();
      const std::string piece = text.substr(at, length());
      text.insert(position(), piece);
      return "duplication";
    }
    case 4: {  // truncate
      text.resize(position());
      return "truncation";
    }
    case 5:
    case 6:
    case 7: {  // swap an attribute value (the most productive edit: it reaches the validation)
      const Spans spans = find_spans(text);
      if (spans.values.empty()) return "none";
      const auto [at, n] = rng.pick(spans.values);
      text.replace(at, n, rng.pick(nasty_values()));
      return "value swap";
    }
    case 8: {  // swap an element name with another one of the file
      const Spans spans = find_spans(text);
      if (spans.element_names.empty()) return "none";
      const auto [at, n] = rng.pick(spans.element_names);
      const auto [from, m] = rng.pick(spans.element_names);
      text.replace(at, n, text.substr(from, m));
      return "element name swap";
    }
    case 9: {  // swap an attribute name with another one of the file
      const Spans spans = find_spans(text);
      if (spans.attribute_names.empty()) return "none";
      const auto [at, n] = rng.pick(spans.attribute_names);
      const auto [from, m] = rng.pick(spans.attribute_names);
      text.replace(at, n, text.substr(from, m));
      return "attribute name swap";
    }
    case 10: {  // insert a piece of syntax
      text.insert(position(), rng.pick(kTokens));
      return "token insertion";
    }
    case 11: {  // insert binary garbage
      std::string garbage(rng.below(32) + 1, '\0');
      for (char& c : garbage) c = static_cast<char>(rng.below(256));
      text.insert(position(), garbage);
      return "garbage insertion";
    }
    default: {  // nest elements around the tinyxml2 depth limit (100), or far past it
      const std::size_t depth = rng.one_in(4) ? rng.below(5000) : 90 + rng.below(20);
      std::string open, close;
      for (std::size_t d = 0; d < depth; ++d) {
        open += "<n>";
        close += "</n>";
      }
      text.insert(position(), rng.one_in(2) ? open + close : open);
      return "nesting";
    }
  }
}

// Inputs made from nothing: random bytes, random syntax soup, deep nesting inside a valid root.
std::string generate(Rng& rng) {
  switch (rng.below(3)) {
    case 0: {
      std::string bytes(rng.below(4096), '\0');
      for (char& c : bytes) c = static_cast<char>(rng.below(256));
      return bytes;
    }
    case 1: {
      std::string soup;
      const std::size_t n = rng.below(200);
      for (std::size_t i = 0; i < n; ++i) {
        soup += rng.one_in(3) ? rng.pick(nasty_values()).substr(0, 64) : std::string(rng.pick(kTokens));
      }
      return soup;
    }
    default: {
      const std::size_t depth = rng.below(20000);
      std::string text = "<argos-configuration>";
      for (std::size_t d = 0; d < depth; ++d) text += "<framework>";
      return text + "</argos-configuration>";
    }
  }
}

std::uint64_t iteration_seed(std::uint64_t seed, std::uint64_t iteration) {
  Rng mix(seed ^ (iteration * 0xD1B54A32D192ED03ULL));
  return mix.next();
}

struct Iteration {
  std::string input;
  std::string edits;  // what was done, e.g. "thesis.argos: value swap, deletion"
};

Iteration make_input(const std::vector<std::pair<std::string, std::string>>& seeds, std::uint64_t seed,
                     std::uint64_t iteration) {
  Rng rng(iteration_seed(seed, iteration));
  Iteration it;
  if (rng.one_in(20)) {
    it.input = generate(rng);
    it.edits = "generated";
    return it;
  }
  // The thesis file most of the time: it is the real format, so edits reach deep into the validation.
  const auto& [name, text] = rng.one_in(3) ? rng.pick(seeds) : seeds.front();
  it.input = text;
  it.edits = name + ":";
  const std::size_t edits = 1 + rng.below(rng.one_in(4) ? 8 : 3);
  for (std::size_t e = 0; e < edits; ++e) it.edits += " " + mutate_once(it.input, rng);
  return it;
}

TEST(ScenarioFuzz, MutatedScenariosLoadOrFailOnOneLine) {
  std::vector<std::pair<std::string, std::string>> seeds = {{"thesis.argos", read_file(kThesis)}};
  ASSERT_FALSE(seeds.front().second.empty()) << kThesis;
  for (const fs::path& file : corpus_files()) seeds.emplace_back(file.filename().string(), read_file(file.string()));

  const std::uint64_t seed = env_u64("SWARM_FUZZ_SEED", kSeed);
  std::uint64_t first = 0;
  std::uint64_t count = env_u64("SWARM_FUZZ_ITERATIONS", kDefaultIterations);
  const bool replay = std::getenv("SWARM_FUZZ_ITERATION") != nullptr;
  if (replay) {
    first = env_u64("SWARM_FUZZ_ITERATION", 0);
    count = 1;
  }

  CrashReporter crash_reporter;
  HangWatchdog watchdog;
  std::uint64_t loaded = 0, refused = 0, failures = 0;
  double slowest = 0;
  std::uint64_t slowest_iteration = 0;
  const auto started = std::chrono::steady_clock::now();
  for (std::uint64_t i = first; i < first + count; ++i) {
    const Iteration it = make_input(seeds, seed, i);
    if (replay) {
      const std::string path = (fs::temp_directory_path() / ("scenario_fuzz_" + std::to_string(i) + ".argos")).string();
      std::ofstream(path, std::ios::binary) << it.input;
      std::printf("iteration %llu (%s) written to %s\n", static_cast<unsigned long long>(i), it.edits.c_str(),
                  path.c_str());
    }
    current_iteration = static_cast<std::sig_atomic_t>(i);
    watchdog.begin(i, &it.input);
    const auto t0 = std::chrono::steady_clock::now();
    const Outcome outcome = try_parse(it.input, kName);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    watchdog.begin(i, nullptr);
    if (seconds > slowest) {
      slowest = seconds;
      slowest_iteration = i;
    }
    (outcome.loaded ? loaded : refused) += 1;
    if (replay) std::printf("  %s\n", outcome.loaded ? "loaded" : outcome.message.c_str());
    if (!outcome.violation.empty()) {
      ++failures;
      const std::string path =
          (fs::temp_directory_path() / ("scenario_fuzz_failure_" + std::to_string(i) + ".argos")).string();
      std::ofstream(path, std::ios::binary) << it.input;
      ADD_FAILURE() << "iteration " << i << " (" << it.edits << "): " << outcome.violation << "\n  message: "
                    << outcome.message.substr(0, 300) << "\n  input: " << path
                    << "\n  replay: SWARM_FUZZ_ITERATION=" << i;
      if (failures >= 10) break;
    }
  }
  current_iteration = -1;
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("scenario fuzz: %llu iterations from %llu, seed %#llx: %llu loaded, %llu refused, %.2f s "
              "(slowest: iteration %llu, %.1f ms)\n",
              static_cast<unsigned long long>(loaded + refused), static_cast<unsigned long long>(first),
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(loaded),
              static_cast<unsigned long long>(refused), total, static_cast<unsigned long long>(slowest_iteration),
              slowest * 1e3);
  // The fuzzer must not only produce garbage: some edits keep the file valid (a swapped value in range, an
  // edit inside a comment), and those must load. Without this the validation paths behind the parse go untested.
  if (!replay && count >= 1000) {
    EXPECT_GT(loaded, count / 50) << "too few mutants load: the mutations no longer reach the validation";
    EXPECT_GT(refused, count / 2);
  }
}

}  // namespace
}  // namespace swarm::scenario
