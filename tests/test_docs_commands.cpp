// The documentation against the programs it describes, as a new user meets both: every command
// line in README.md, docs/*.md and examples/*/README.md passes only flags that the named program's
// --help lists; the quadcopter options table of examples/quadcopter/README.md is --help's option
// list; docs/quadcopter.md "Experiment" names every option of `quadcopter experiment --help`; the
// default flight's output printed in README.md and examples/quadcopter/README.md is the program's.
// Wiring (program paths, source folder): tests/docs_commands.cmake.
#include <catch2/catch.hpp>

#if defined(QUADCOPTER_PROGRAM) && defined(RCAC_REPLAY_PATH) && defined(RCAC_SOURCE_DIR)

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "program_scratch.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = RCAC_SOURCE_DIR;

/// stdout of `cmd` run by the shell (stderr discarded).
std::string capture(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>/dev/null").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

/// Every long flag in `text`: "--" then a lowercase letter, then letters, digits and '-', not
/// preceded by a letter, digit, '-' or '_' (so "a--b" and "---" are not flags).
std::set<std::string> flags_in(const std::string& text) {
  std::set<std::string> flags;
  const auto word = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_';
  };
  for (std::size_t i = 0; i + 2 < text.size(); ++i) {
    if (text[i] != '-' || text[i + 1] != '-' || !std::islower(static_cast<unsigned char>(text[i + 2])) ||
        (i > 0 && word(text[i - 1])))
      continue;
    std::size_t j = i + 2;
    while (j < text.size() && (std::islower(static_cast<unsigned char>(text[j])) ||
                               std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '-'))
      ++j;
    flags.insert(text.substr(i, j - i));
    i = j;
  }
  return flags;
}

/// The options a help text defines: the flags at the start of its option lines (an indented line
/// whose first character is '-', up to the first double space: "  -q,--quiet   ...").
std::set<std::string> options_of(const std::string& help) {
  std::set<std::string> options;
  for (const std::string& line : lines_of(help)) {
    const auto first = line.find_first_not_of(' ');
    if (first == 0 || first == std::string::npos || line[first] != '-') continue;
    const auto end = line.find("  ", first);
    for (const auto& f : flags_in(line.substr(first, end == std::string::npos ? end : end - first)))
      options.insert(f);
  }
  return options;
}

/// The program a command token names: "q" (quadcopter, also through scripts/run.sh), "r"
/// (rcac-replay), or "" (not a program).
std::string program_of(const std::string& token) {
  if (token == "scripts/run.sh") return "q";
  const auto slash = token.rfind('/');
  const std::string base = slash == std::string::npos ? token : token.substr(slash + 1);
  if (base == "quadcopter") return "q";
  if (base == "rcac-replay") return "r";
  return "";
}

/// The command lines of a Markdown text: the lines of code blocks (fenced or indented by four
/// spaces; a trailing backslash joins the next line; a " #" comment is dropped) and the inline
/// code spans of the prose (which may run over a line break).
std::vector<std::string> command_chunks(const std::string& markdown) {
  std::vector<std::string> chunks;
  std::string prose, pending;
  bool fenced = false;
  for (const std::string& line : lines_of(markdown)) {
    if (starts_with(line, "```")) {
      fenced = !fenced;
      continue;
    }
    if (!fenced && !starts_with(line, "    ")) {
      prose += line + "\n";
      continue;
    }
    std::string code = line.substr(0, line.find(" #"));
    if (!pending.empty()) code = pending + " " + code;
    const auto last = code.find_last_not_of(' ');
    if (last != std::string::npos && code[last] == '\\') {
      pending = code.substr(0, last);
      continue;
    }
    pending.clear();
    chunks.push_back(code);
  }
  for (std::size_t open = prose.find('`'); open != std::string::npos;) {
    const std::size_t close = prose.find('`', open + 1);
    if (close == std::string::npos) break;
    std::string span = prose.substr(open + 1, close - open - 1);
    for (char& c : span)
      if (c == '\n') c = ' ';
    chunks.push_back(span);
    open = prose.find('`', close + 1);
  }
  return chunks;
}

struct Use {
  std::string program, subcommand, flag, chunk;
};

/// Every (program, subcommand, flag) a chunk passes: the arguments of each program token up to
/// the next program token, a pipe, "&&" or ";".
std::vector<Use> uses_in(const std::string& chunk) {
  std::vector<std::string> tokens;
  std::istringstream in(chunk);
  for (std::string t; in >> t;) tokens.push_back(t);
  std::vector<Use> uses;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string program = program_of(tokens[i]);
    if (program.empty()) continue;
    std::string sub;
    std::size_t k = i + 1;
    if (program == "q" && k < tokens.size() &&
        (tokens[k] == "experiment" || tokens[k] == "experiment-merge" || tokens[k] == "margin" ||
         tokens[k] == "fly"))
      sub = tokens[k++];
    for (; k < tokens.size(); ++k) {
      const std::string& t = tokens[k];
      if (!program_of(t).empty() || t == "|" || t == "&&" || t.find(';') != std::string::npos) break;
      for (const auto& f : flags_in(t)) uses.push_back({program, sub, f, chunk});
    }
  }
  return uses;
}

/// The section of a Markdown text that starts with the heading line `heading` (to the next
/// heading of the same level, or the end).
std::string section(const std::string& markdown, const std::string& heading) {
  const auto at = markdown.find("\n" + heading);
  if (at == std::string::npos) return "";
  const std::string level = heading.substr(0, heading.find(' ') + 1);
  const auto end = markdown.find("\n" + level, at + heading.size());
  return markdown.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

std::vector<fs::path> markdown_files() {
  std::vector<fs::path> files{kSource / "README.md"};
  for (const auto& e : fs::directory_iterator(kSource / "docs"))
    if (e.path().extension() == ".md") files.push_back(e.path());
  for (const auto& e : fs::directory_iterator(kSource / "examples"))
    if (fs::exists(e.path() / "README.md")) files.push_back(e.path() / "README.md");
  return files;
}

/// The lines of a printed flight summary from its first line on, without the machine-dependent
/// "wall time" line; `indent` characters are dropped from each line.
std::vector<std::string> printed_summary(const std::string& text, std::size_t indent) {
  std::vector<std::string> out;
  bool in = false;
  for (const std::string& raw : lines_of(text)) {
    const std::string line = raw.size() >= indent ? raw.substr(indent) : std::string();
    if (!in && starts_with(line, "quadcopter: x500-gz, fixed, Hilbert order 2, double, seed 1,")) in = true;
    if (!in) continue;
    if (!starts_with(line, "quadcopter:") && !starts_with(line, "  ")) break;
    if (!starts_with(line, "  wall time")) out.push_back(line);
  }
  return out;
}

}  // namespace

TEST_CASE("docs: every command line passes only flags the program's --help lists", "[docs]") {
  const std::string q = quoted(QUADCOPTER_PROGRAM), r = quoted(RCAC_REPLAY_PATH);
  std::map<std::string, std::set<std::string>> help{
      {"q", flags_in(capture(q + " --help"))},
      {"q fly", flags_in(capture(q + " fly --help"))},
      {"q experiment", flags_in(capture(q + " experiment --help"))},
      {"q experiment-merge", flags_in(capture(q + " experiment --help"))},
      {"q margin", flags_in(capture(q + " margin --help"))},
      {"r", flags_in(capture(r + " --help"))}};
  for (const auto& [name, flags] : help) {
    INFO(name);
    REQUIRE(flags.count("--help") == 1);  // the help ran
  }
  std::size_t checked = 0;
  for (const fs::path& file : markdown_files()) {
    for (const std::string& chunk : command_chunks(rcac_test::slurp(file))) {
      for (const Use& u : uses_in(chunk)) {
        const std::string key = u.program + (u.subcommand.empty() ? "" : " " + u.subcommand);
        INFO(file.string() << ": " << u.chunk);
        CHECK(help.at(key).count(u.flag) == 1);
        ++checked;
      }
    }
  }
  CHECK(checked > 50);  // the scan found the commands (95 flags in README, docs, examples)
}

TEST_CASE("docs: the quadcopter options table of examples/quadcopter/README.md is --help's",
          "[docs]") {
  const std::string table_section =
      section(rcac_test::slurp(kSource / "examples/quadcopter/README.md"), "## Options");
  std::string rows;
  for (const std::string& line : lines_of(table_section))
    if (starts_with(line, "| `")) rows += line + "\n";
  REQUIRE(!rows.empty());
  const std::set<std::string> documented = flags_in(rows);
  const std::set<std::string> options = options_of(capture(quoted(QUADCOPTER_PROGRAM) + " --help"));
  REQUIRE(options.size() > 40);
  for (const std::string& f : options) {
    INFO("in --help, not in the table: " << f);
    CHECK(documented.count(f) == 1);
  }
  for (const std::string& f : documented) {
    INFO("in the table, not in --help: " << f);
    CHECK(options.count(f) == 1);
  }
}

TEST_CASE("docs: docs/quadcopter.md \"Experiment\" names every option of experiment --help",
          "[docs]") {
  const std::string text =
      section(rcac_test::slurp(kSource / "docs/quadcopter.md"), "## Experiment");
  REQUIRE(!text.empty());
  const std::set<std::string> named = flags_in(text);
  const std::set<std::string> options =
      options_of(capture(quoted(QUADCOPTER_PROGRAM) + " experiment --help"));
  REQUIRE(options.size() > 20);
  for (const std::string& f : options) {
    INFO(f);
    CHECK(named.count(f) == 1);
  }
}

TEST_CASE("docs: the default flight's output shown in the READMEs is the program's", "[docs]") {
  const fs::path dir = rcac_test::scratch_dir("rcac_docs_test_");
  const std::vector<std::string> actual =
      printed_summary(capture("cd " + quoted(dir.string()) + " && " + quoted(QUADCOPTER_PROGRAM)), 0);
  REQUIRE(actual.size() >= 4);
  const std::vector<std::string> readme = printed_summary(rcac_test::slurp(kSource / "README.md"), 0);
  const std::vector<std::string> example =
      printed_summary(rcac_test::slurp(kSource / "examples/quadcopter/README.md"), 4);
  CHECK(readme == actual);
  CHECK(example == actual);
}

TEST_CASE("docs: the experiment's summary.md footnote prints its settings as given", "[docs]") {
  const fs::path dir = rcac_test::scratch_dir("rcac_docs_test_") / "experiment";
  fs::remove_all(dir);
  capture(quoted(QUADCOPTER_PROGRAM) + " experiment --out " + quoted(dir.string()) +
          " --seeds 1 --alpha 1 --duration 3 --log-seeds 2");
  const std::string md = rcac_test::slurp(dir / "summary.md");
  INFO(md);
  CHECK(md.find("over seeds 1; gyro noise 0.01 rad/s; HF cutoff 10 Hz;") != std::string::npos);
}

#endif
