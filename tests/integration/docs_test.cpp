// The README stays true: it names every subcommand `facetrack help` lists and every scenario in
// config/scenarios/.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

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
