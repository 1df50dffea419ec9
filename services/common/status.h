#pragma once
// Publishing a job's status from a service: the state and a message, stamped now.

#include <string>

#include "dtgrasp.h"
#include "messages/job.h"
#include "service.h"
#include "transport/dds.h"

namespace dtgrasp::service {

/// Writes JobStatus {job, state, message, stamp now}; the progress fields stay 0 (the
/// ranker's SIMULATING statuses carry them). Throws transport::DdsError.
inline void PublishStatus(transport::Writer<dtgrasp_msg_JobStatus>& writer, const std::string& job,
                          messages::JobState state, const std::string& message) {
  messages::JobStatus status;
  status.job_id = job;
  status.state = state;
  status.message = message;
  status.stamp_us = NowMicros();
  writer.Write(messages::JobStatusOut(status).sample());
}

}  // namespace dtgrasp::service
