// iom_consumer URL: asks the daemon at URL for its version and tasks
// through the installed iom::client; prints "consumer ok <version> <tasks>".
#include <iom/client.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: iom_consumer URL\n");
    return 2;
  }
  iom::client::Client client(argv[1]);
  iom::client::Result<iom::client::VersionInfo> version = client.Version();
  if (!version.ok()) {
    std::fprintf(stderr, "%s\n", version.error().ToString().c_str());
    return 1;
  }
  iom::client::Result<iom::client::TaskList> tasks = client.ListTasks();
  if (!tasks.ok()) {
    std::fprintf(stderr, "%s\n", tasks.error().ToString().c_str());
    return 1;
  }
  std::printf("consumer ok %s %zu\n", version->iomd.c_str(),
              tasks->data.size());
  return 0;
}
