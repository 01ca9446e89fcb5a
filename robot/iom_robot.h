// iom_robot: the robot side of IOM as a library, for controllers that embed
// the recall → act → post loop instead of running the iom-robot binary
// (docs/robot.md, "Embedding iom_robot"). CMake target `iom_robot`, built in
// the IOM source tree; it links iom_client, iom_policy and iom_proto.
//
// What it holds:
//   FrameSource, VideoCamera     frames as JPEG (OpenCV VideoCapture: a
//                                device index, a video file, a stream URL)
//   SkillExecutor, MakeExecutor  how one op runs: an external command per
//                                op, an HTTP skill endpoint, or a script
//   Spool, SpoolFlusher          the durable outbox of encounters, and a
//                                thread that re-sends it
//   LoadTask                     the task model: daemon, cache, built-in
//   EncounterRunner              one encounter end to end
//
// A controller with its own camera and skills implements FrameSource and
// SkillExecutor and hands them to an EncounterRunner:
//
//   iom::client::Client client(client_options);
//   auto spool = iom::robot::Spool::Open("/var/lib/robot/iom-spool");
//   auto task = iom::robot::LoadTask(&client, "microwave",
//                                    "/var/lib/robot/iom-spool/tasks");
//   MyCamera camera;                 // : iom::robot::FrameSource
//   MySkills skills;                 // : iom::robot::SkillExecutor
//   iom::robot::SpoolFlusher flusher(spool->get(), &client,
//                                    std::chrono::seconds(5));
//   flusher.Start();                 // earlier outages drain meanwhile
//   iom::robot::EncounterRunner runner(options, &client, &skills, &camera,
//                                      spool->get());
//   auto report = runner.RunEncounter(task->task);  // per object
//
// Errors: every call returns Status/StatusOr (proto/status.h) or a result
// struct; nothing throws across this interface. OpenCV, JSON and HTTP
// exceptions are caught inside the adapters that use those libraries.
//
// Ownership: objects that take pointers borrow them; the caller keeps the
// client, camera, executor, spool and task alive for as long as the
// runner or flusher that uses them. Factories (Open, Create, MakeExecutor)
// return std::unique_ptr the caller owns.
//
// Thread-safety: an EncounterRunner runs one encounter at a time, and its
// camera and executor are called only from the thread running it. Use one
// runner (with its own camera and executor) per concurrently handled
// object. A Spool, and the iom::client::Client, may be shared by all
// threads and by a SpoolFlusher; the spool's claims keep a background
// flush from posting an encounter its runner is posting. Two processes on
// one spool directory are safe too: each encounter carries an idempotency
// key, so a double post is stored once.
#ifndef IOM_ROBOT_IOM_ROBOT_H_
#define IOM_ROBOT_IOM_ROBOT_H_

#include "robot/camera.h"             // IWYU pragma: export
#include "robot/command_executor.h"   // IWYU pragma: export
#include "robot/encounter_runner.h"   // IWYU pragma: export
#include "robot/executor.h"           // IWYU pragma: export
#include "robot/http_executor.h"      // IWYU pragma: export
#include "robot/scripted_executor.h"  // IWYU pragma: export
#include "robot/spool.h"              // IWYU pragma: export
#include "robot/spool_flusher.h"      // IWYU pragma: export
#include "robot/task_source.h"        // IWYU pragma: export

#endif  // IOM_ROBOT_IOM_ROBOT_H_
