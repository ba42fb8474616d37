// deploy --use-services: the ground station's calls of Crazyswarm2's services, none of which
// may hold up the control loop. A call is started on one tick; poll() on every later tick sends
// it once the service is matched and then looks for its reply; a call that has not been sent,
// or not answered, within the timeout has failed (the caller decides what is then safe). Every
// call is kept, with its times and outcome, for the log and the summary.
#pragma once

#include <nlohmann/json.hpp>

#include <dener/dds.h>

#include <string>
#include <vector>

#include "dds_support.hpp"

namespace dener_cli {

class ServiceCalls {
 public:
  enum class State { waiting, sent, replied, failed };

  struct Call {
    dener_dds_service_request req{};
    double started = 0, sent = -1, ended = -1;  // seconds into the run; -1: not yet
    double timeout = 0;  // seconds to wait for a matched server, then again for the reply
    int64_t seq = 0;
    State state = State::waiting;
    std::string outcome = "pending";  // replied | no server matched | no reply | pending
  };

  ServiceCalls(dener_dds_node* node, EventLog& log) : node_(node), log_(log) {
    calls_.reserve(16);  // a run makes a handful
  }

  // Starts a call at t that fails after `timeout` seconds without a matched server, or as long
  // again without its reply; returns its id. It goes out at once if the service is ready, else
  // on a later poll().
  size_t start(const dener_dds_service_request& req, double t, double timeout) {
    Call c;
    c.req = req;
    c.started = t;
    c.timeout = timeout;
    calls_.push_back(c);
    advance(calls_.back(), t);
    return calls_.size() - 1;
  }

  // Every open call one step on (advance).
  void poll(double t) {
    for (Call& c : calls_) advance(c, t);
  }

  State state(size_t id) const { return calls_[id].state; }

  // Whether a call is still waiting to go out or for its reply.
  bool busy() const {
    for (const Call& c : calls_)
      if (c.state == State::waiting || c.state == State::sent) return true;
    return false;
  }

  // The calls for the summary, in the order they were started.
  nlohmann::ordered_json json() const {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const Call& c : calls_) {
      nlohmann::ordered_json j;
      j["service"] = name(c);
      j["started"] = c.started;
      j["sent"] = c.sent >= 0 ? nlohmann::ordered_json(c.sent) : nlohmann::ordered_json(nullptr);
      j["ended"] = c.ended >= 0 ? nlohmann::ordered_json(c.ended) : nlohmann::ordered_json(nullptr);
      j["outcome"] = c.outcome;
      j["timeout"] = c.timeout;
      j["seq"] = c.seq;
      j["group_mask"] = c.req.group_mask;
      if (c.req.service == DENER_DDS_SERVICE_TAKEOFF || c.req.service == DENER_DDS_SERVICE_LAND) {
        j["height"] = c.req.height;
        j["duration"] = c.req.duration;
      } else if (c.req.service == DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP) {
        j["remain_valid_ms"] = c.req.remain_valid_ms;
      }
      a.push_back(j);
    }
    return a;
  }

  static const char* name(const Call& c) { return dener_dds_service_name(c.req.service); }

 private:
  // Sends a waiting call whose service is ready, looks for a sent call's reply, fails one past
  // its timeout (logged).
  void advance(Call& c, double t) {
    if (c.state == State::waiting) {
      int32_t ready = 0;
      check_dds(dener_dds_service_ready_get(node_, c.req.service, &ready), "dener_dds_service_ready_get");
      if (ready) {
        check_dds(dener_dds_service_call(node_, &c.req, &c.seq), "dener_dds_service_call");
        c.sent = t;
        c.state = State::sent;
        log_.line(true, "%s called (request %lld)", name(c), static_cast<long long>(c.seq));
      } else if (t - c.started > c.timeout) {
        end(c, t, State::failed, "no server matched");
      }
    }
    if (c.state == State::sent) {
      int32_t replied = 0;
      check_dds(dener_dds_service_reply_take(node_, c.req.service, c.seq, &replied), "dener_dds_service_reply_take");
      if (replied)
        end(c, t, State::replied, "replied");
      else if (t - c.sent > c.timeout)
        end(c, t, State::failed, "no reply");
    }
  }

  void end(Call& c, double t, State s, const char* outcome) {
    c.state = s;
    c.ended = t;
    c.outcome = outcome;
    if (s == State::replied)
      log_.line(true, "%s replied after %.3f s", name(c), t - c.sent);
    else
      log_.line(true, "%s FAILED: %s within %.3g s", name(c), outcome, c.timeout);
  }

  dener_dds_node* node_;
  EventLog& log_;
  std::vector<Call> calls_;
};

}  // namespace dener_cli
