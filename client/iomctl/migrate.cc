#include "client/iomctl/migrate.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace iom::ctl {

int ExecIomdMigrate(int argc, char** argv) {
  std::vector<char*> args;
  std::string name = "iomd";
  args.push_back(name.data());
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  std::error_code ec;
  const std::filesystem::path self =
      std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::string beside = (self.parent_path() / "iomd").string();
    if (::access(beside.c_str(), X_OK) == 0) {
      ::execv(beside.c_str(), args.data());
      std::cerr << "iomctl migrate: cannot run " << beside << ": "
                << std::strerror(errno) << "\n";
      return 1;
    }
  }
  ::execvp("iomd", args.data());
  std::cerr << "iomctl migrate: cannot run iomd (looked beside iomctl and on "
               "PATH): "
            << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace iom::ctl
