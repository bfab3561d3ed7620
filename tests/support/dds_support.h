// What DDS tests share: a domain id of their own, the RunContext of a test component, and a
// probe that collects a topic's samples for the test to wait on (never sleep).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

#include "facetrack/runtime/component.h"
#include "facetrack/runtime/config_reader.h"
#include "test_support.h"

namespace facetrack::test {

// A component's config struct read from YAML through its declare(), as the deployment reads it.
config::ConfigNode yaml_config(const std::string& yaml);
template <class T>
T config_from_yaml(const std::string& yaml) {
  config::ConfigNode node = yaml_config(yaml);
  T c;
  config::FieldReader reader(node);
  declare(reader, c);
  node.finish();
  return c;
}

// A RunContext on the loopback profile for robot "testbot".
runtime::RunContext test_context(int domain, runtime::ClockMode clock, std::uint32_t frames);

// Samples pushed from a listener thread; the test waits on the condition.
template <class T>
struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::vector<T> samples;
  void push(const T& s) {
    {
      std::lock_guard<std::mutex> l(m);
      samples.push_back(s);
    }
    cv.notify_all();
  }
  template <class Pred>
  bool wait(Pred done, std::chrono::seconds timeout = std::chrono::seconds(30)) {
    std::unique_lock<std::mutex> l(m);
    return cv.wait_for(l, timeout, [&] { return done(samples); });
  }
};

// An Inbox fed by its own reader of Msg's topic.
template <class Msg>
struct Probe : Inbox<Msg> {
  explicit Probe(runtime::Participant& p) : reader(p, [this](const Msg& s) { this->push(s); }) {}
  runtime::Reader<Msg> reader;
};

}  // namespace facetrack::test
