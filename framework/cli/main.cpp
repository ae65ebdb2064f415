#include <cstdio>

#include "cohandle/version.h"

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--version") {
    std::printf("cohandle %s (plugin ABI %d.%d)\n", cohandle::version().c_str(), COHANDLE_PLUGIN_ABI_MAJOR,
                COHANDLE_PLUGIN_ABI_MINOR);
    return 0;
  }
  return 0;
}
