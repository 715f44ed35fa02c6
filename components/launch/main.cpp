// magtensor-launch HOST.xml: runs and supervises one host's components (launch_main.cpp).
#include "launch_main.hpp"

int main(int argc, char** argv) { return magtensor::launch::launchMain(argc, argv); }
