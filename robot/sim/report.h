// The evaluation report: JSON (shaped as the simulator issue fixes:
// {"tasks": {"<task>": {"Random": {"ops", "success"}, "GT": ..., "IOM": ...,
// "recovery"}}}), a text table, and the paper's numbers beside ours.
#ifndef IOM_ROBOT_SIM_REPORT_H_
#define IOM_ROBOT_SIM_REPORT_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robot/sim/evaluator.h"

namespace iom::sim {

nlohmann::json ReportJson(const EvalConfig& config,
                          const std::vector<TaskReport>& tasks);
std::string ReportTable(const std::vector<TaskReport>& tasks);

// The paper's main results table (ops per successful repeat episode and
// success), for the tasks it has.
nlohmann::json PaperNumbers(const std::string& task);

// A PNG: per task, ops per successful episode by encounter index for each
// variant, with the table's numbers. kInternal if it cannot be written.
Status WritePlot(const std::vector<TaskReport>& tasks, const std::string& path);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_REPORT_H_
