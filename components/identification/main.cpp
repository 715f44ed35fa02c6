// magtensor-identification: see identification_node.hpp and --help.
#include "identification_node.hpp"
#include "magtensor/dds/process.hpp"

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("identification", [&] {
    auto config = magtensor::identificationConfigFromCommandLine(argc, argv);
    if (!config) return 0;
    magtensor::IdentificationNode node(std::move(*config));
    return node.run();
  });
}
