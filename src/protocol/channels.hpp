// LCM channel names of the ilogmr system and the default transport URL.
#pragma once

namespace ilogmr::channels {

inline constexpr const char* kState = "ILOGMR_STATE";      //!< arm_state_t, sim -> all
inline constexpr const char* kCommand = "ILOGMR_COMMAND";  //!< velocity_command_t, controller/teacher -> sim
inline constexpr const char* kReset = "ILOGMR_RESET";      //!< scene_reset_t, teacher/experiment -> sim
inline constexpr const char* kDemoEvent =
    "ILOGMR_DEMO_EVENT";                                 //!< demo_event_t, teacher -> recorder, recorder -> controller
inline constexpr const char* kSample = "ILOGMR_SAMPLE";  //!< demo_sample_t, recorder -> controller
inline constexpr const char* kMode = "ILOGMR_MODE";      //!< controller_mode_t, user/experiment -> controller
inline constexpr const char* kStatus = "ILOGMR_STATUS";  //!< controller_status_t, controller -> all

// A declared task space's robot (controller --task-space FILE whose state is not the arm's):
inline constexpr const char* kTaskState = "ILOGMR_TASK_STATE";  //!< task_state_t, robot/sim3d -> all
//! task_command_t, controller/teacher -> robot/sim3d
inline constexpr const char* kTaskCommand = "ILOGMR_TASK_COMMAND";
inline constexpr const char* kTaskReset = "ILOGMR_TASK_RESET";    //!< scene3d_reset_t, runner -> sim3d
inline constexpr const char* kTaskScene = "ILOGMR_TASK_SCENE";    //!< task_reset_t, runner -> sim3d (any space)
inline constexpr const char* kTaskSample = "ILOGMR_TASK_SAMPLE";  //!< task_sample_t, recorder -> controller

//! UDP multicast on the host only: ttl=0 keeps every packet on this machine.
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

}  // namespace ilogmr::channels
