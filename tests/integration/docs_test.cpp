// The docs stay true: the README names every subcommand `facetrack help` lists and every scenario
// in config/scenarios/; docs/topics.md's table and the outside Cyclone subscriber list the topics
// as the topic table (runtime/topics.h) declares them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "facetrack/runtime/topics.h"
#include "test_support.h"

namespace ft = facetrack::test;

TEST(Readme, NamesEverySubcommand) {
  const std::string readme = ft::read_file(ft::source_dir() + "/README.md");
  const ft::ProcessResult help = ft::run_facetrack({"help"}, 30);
  ASSERT_EQ(help.exit_code, 0) << help.output;
  std::istringstream in(help.output.substr(help.output.find("commands:")));
  int named = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  ", 0) != 0) continue;
    const std::string name = line.substr(2, line.find(' ', 2) - 2);
    if (name == "help") continue;
    ++named;
    EXPECT_NE(readme.find("facetrack " + name), std::string::npos)
        << "README.md never shows `facetrack " << name << "`";
  }
  EXPECT_GE(named, 10);
}

TEST(Readme, NamesEveryScenario) {
  const std::string readme = ft::read_file(ft::source_dir() + "/README.md");
  int named = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ft::source_dir() + "/config/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    ++named;
    const std::string stem = entry.path().stem().string();
    EXPECT_NE(readme.find("`" + stem + "`"), std::string::npos) << "README.md never names scenario " << stem;
  }
  EXPECT_GE(named, 9);
}

namespace {

namespace rt = facetrack::runtime;

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(' ');
  const auto b = s.find_last_not_of(' ');
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// A table cell's names: what the parentheses say is a qualifier, "—" is none.
std::set<std::string> names_in(std::string cell) {
  cell = std::regex_replace(cell, std::regex("\\([^)]*\\)"), "");
  std::set<std::string> names;
  std::istringstream in(cell);
  for (std::string n; std::getline(in, n, ',');)
    if (const std::string t = trim(n); !t.empty() && t != "—") names.insert(t);
  return names;
}

}  // namespace

TEST(TopicsDoc, TheTableListsEveryTopicWithItsTypeWriterReadersAndQosAsDeclared) {
  const std::string doc = ft::read_file(ft::source_dir() + "/docs/topics.md");
  std::map<std::string, std::vector<std::string>> rows;  // suffix -> cells
  std::istringstream in(doc);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream cs(line.substr(1));
    for (std::string c; std::getline(cs, c, '|');) cells.push_back(trim(c));
    ASSERT_EQ(cells.size(), 5u) << line;
    const std::string suffix = cells[0].substr(1, cells[0].size() - 2);
    EXPECT_TRUE(rows.emplace(suffix, cells).second) << suffix << " is listed twice";
  }
  for (const auto& t : rt::topic_table()) {
    SCOPED_TRACE(t.suffix);
    ASSERT_EQ(rows.count(t.suffix), 1u) << "docs/topics.md does not list " << t.suffix;
    const auto& cells = rows[t.suffix];
    EXPECT_EQ(cells[1], "`" + t.type + "`");
    EXPECT_EQ(names_in(cells[2]), std::set<std::string>{t.publisher});
    EXPECT_EQ(names_in(cells[3]), std::set<std::string>(t.readers.begin(), t.readers.end()));
    EXPECT_EQ(cells[4], rt::topic_kind_name(t.kind));
    rows.erase(t.suffix);
  }
  for (const auto& [suffix, cells] : rows)
    ADD_FAILURE() << "docs/topics.md lists " << suffix << ", no topic of the table";
}

// The Cyclone subscriber (tests/outside) is other people's code generator and a hand-written table
// of its own: it must read every topic, each best effort exactly when the table's QoS is
// observation's (a reliable reader never matches a best-effort writer).
TEST(TopicsDoc, TheOutsideCycloneSubscriberReadsEveryTopicWithItsReliability) {
  const std::string source = ft::read_file(ft::source_dir() + "/tests/outside/cyclone_sub.c");
  const std::regex row("\\{\"([a-z_]+)\", ([01]), &([A-Za-z_]+)_desc");
  std::map<std::string, std::pair<bool, std::string>> listed;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), row); it != std::sregex_iterator(); ++it)
    // idlc names a type by its modules joined with '_': facetrack_msg_RobotState.
    listed[(*it)[1]] = {(*it)[2] == "1", std::regex_replace((*it)[3].str(), std::regex("_"), "::")};
  for (const auto& t : rt::topic_table()) {
    SCOPED_TRACE(t.suffix);
    ASSERT_EQ(listed.count(t.suffix), 1u) << "cyclone_sub.c does not read " << t.suffix;
    EXPECT_EQ(listed[t.suffix].first, t.kind == rt::TopicKind::Observation) << "best_effort";
    EXPECT_EQ(listed[t.suffix].second, t.type);
    listed.erase(t.suffix);
  }
  for (const auto& [suffix, v] : listed) ADD_FAILURE() << "cyclone_sub.c reads " << suffix << ", no topic of the table";
}
