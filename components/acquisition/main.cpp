// magtensor-acquisition: see acquisition_node.hpp and --help.
#include "acquisition_node.hpp"
#include "magtensor/dds/process.hpp"

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("acquisition", [&] {
    auto config = magtensor::acquisitionConfigFromCommandLine(argc, argv);
    if (!config) return 0;
    magtensor::AcquisitionNode node(std::move(*config));
    return node.run();
  });
}
