// iom-label: writes K°(p) training conditions for recorded episodes.
//   iom-label [--tasks DIR] [--in episodes.jsonl] [--out labels.jsonl]
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "policy/labeller.h"
#include "proto/catalog.h"

int main(int argc, char** argv) {
  CLI::App app{"Label episodes with their training conditions K°(p)"};
  std::string task_dir, in_path = "-", out_path = "-";
  app.add_option("--tasks", task_dir,
                 "directory of task files (default: the built-in catalog)");
  app.add_option("--in", in_path, "episodes, JSON Lines ('-' = stdin)");
  app.add_option("--out", out_path, "labels, JSON Lines ('-' = stdout)");
  CLI11_PARSE(app, argc, argv);

  auto tasks =
      task_dir.empty() ? iom::BuiltinTasks() : iom::LoadTaskDir(task_dir);
  if (!tasks.ok()) {
    std::cerr << "iom-label: " << tasks.status().ToString() << "\n";
    return 2;
  }
  std::map<std::string, iom::Task> by_name;
  for (iom::Task& t : *tasks) by_name.emplace(t.name(), std::move(t));

  std::ifstream in_file;
  std::ofstream out_file;
  if (in_path != "-") {
    in_file.open(in_path);
    if (!in_file) {
      std::cerr << "iom-label: cannot read " << in_path << "\n";
      return 2;
    }
  }
  if (out_path != "-") out_file.open(out_path);
  std::istream& in = in_path == "-" ? std::cin : in_file;
  std::ostream& out = out_path == "-" ? std::cout : out_file;
  const iom::policy::LabelStats stats =
      iom::policy::LabelStream(by_name, in, out, std::cerr);
  std::cerr << "iom-label: labelled " << stats.labelled << ", rejected "
            << stats.rejected << "\n";
  return stats.rejected == 0 ? 0 : 1;
}
