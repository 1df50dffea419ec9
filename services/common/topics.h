#pragma once
// The ten topics of the pipeline (docs/dds.md §5), created once per participant: each
// service and the CLI use the members they need. Creating a topic costs a few local
// entities, no traffic.

#include "dtgrasp.h"
#include "transport/dds.h"

namespace dtgrasp::service {

struct Topics {
  explicit Topics(const transport::Participant& p)
      : job_request(p, dtgrasp_msg_JobRequest_desc, dtgrasp_msg_JOB_REQUEST_TOPIC),
        job_status(p, dtgrasp_msg_JobStatus_desc, dtgrasp_msg_JOB_STATUS_TOPIC),
        job_control(p, dtgrasp_msg_JobControl_desc, dtgrasp_msg_JOB_CONTROL_TOPIC),
        tree(p, dtgrasp_msg_DecompositionTree_desc, dtgrasp_msg_TREE_TOPIC),
        work_assignment(p, dtgrasp_msg_WorkAssignment_desc, dtgrasp_msg_WORK_ASSIGNMENT_TOPIC),
        worker_status(p, dtgrasp_msg_WorkerStatus_desc, dtgrasp_msg_WORKER_STATUS_TOPIC),
        rounds(p, dtgrasp_msg_PlanRounds_desc, dtgrasp_msg_ROUNDS_TOPIC),
        sim_results(p, dtgrasp_msg_SimResults_desc, dtgrasp_msg_SIM_RESULTS_TOPIC),
        grasp_set(p, dtgrasp_msg_GraspSet_desc, dtgrasp_msg_GRASP_SET_TOPIC),
        environment(p, dtgrasp_msg_Environment_desc, dtgrasp_msg_ENVIRONMENT_TOPIC) {}

  transport::Topic<dtgrasp_msg_JobRequest> job_request;
  transport::Topic<dtgrasp_msg_JobStatus> job_status;
  transport::Topic<dtgrasp_msg_JobControl> job_control;
  transport::Topic<dtgrasp_msg_DecompositionTree> tree;
  transport::Topic<dtgrasp_msg_WorkAssignment> work_assignment;
  transport::Topic<dtgrasp_msg_WorkerStatus> worker_status;
  transport::Topic<dtgrasp_msg_PlanRounds> rounds;
  transport::Topic<dtgrasp_msg_SimResults> sim_results;
  transport::Topic<dtgrasp_msg_GraspSet> grasp_set;
  transport::Topic<dtgrasp_msg_Environment> environment;
};

}  // namespace dtgrasp::service
