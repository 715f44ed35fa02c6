#pragma once
// Reads a scenario XML file (format: deploy/scenarios/FORMAT.md).
#include <stdexcept>
#include <string>

#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

// Raised for a malformed or incomplete scenario. what() reads
// "<file>:<line>: <element path>: <what is wrong>".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& file, int line, const std::string& element,
                const std::string& problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& element() const { return element_; }

 private:
  std::string file_;
  int line_;
  std::string element_;
};

Scenario loadScenarioFile(const std::string& path);
// `source_name` is used in messages in place of a file name.
Scenario parseScenarioXml(const std::string& xml_text, const std::string& source_name);

}  // namespace magtensor
