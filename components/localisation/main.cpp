// magtensor-localisation: see localisation_node.hpp and --help.
#include "localisation_node.hpp"
#include "magtensor/dds/process.hpp"

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("localisation", [&] {
    auto config = magtensor::localisationConfigFromCommandLine(argc, argv);
    if (!config) return 0;
    magtensor::LocalisationNode node(std::move(*config));
    return node.run();
  });
}
