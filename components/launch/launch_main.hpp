#pragma once
// magtensor-launch's command line (kept out of main.cpp so that main stays a few lines).
namespace magtensor::launch {
int launchMain(int argc, char** argv);
}
