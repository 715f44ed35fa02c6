// magtensor-compensation: see compensation_node.hpp and --help.
#include "compensation_node.hpp"
#include "magtensor/dds/process.hpp"

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("compensation", [&] {
    auto config = magtensor::compensationConfigFromCommandLine(argc, argv);
    if (!config) return 0;
    magtensor::CompensationNode node(std::move(*config));
    return node.run();
  });
}
