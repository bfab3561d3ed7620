// The documents of a secure deployment's keystore (facetrack keystore permissions), from the
// topic table: which identity may publish and read which topic.
//
// Inputs:  the robot's name and DDS domain, an identity (a component's name, kToolsIdentity or
//          kBridgeIdentity),
//          validity times as "YYYY-MM-DDTHH:MM:SS" (UTC).
// Outputs: DDS Security governance and permissions XML (OMG DDS Security 1.1, 9.4.1.2-3), unsigned.
#pragma once

#include <string>

namespace facetrack::app {

// The identity of `topics`, `echo`, `hz`, `status` and `record`: it may only read.
inline constexpr const char* kToolsIdentity = "tools";
// The identity of `bridge`: it too may only read, every topic.
inline constexpr const char* kBridgeIdentity = "bridge";

// The domain's rules: no unauthenticated participant, join access control, and discovery,
// liveliness, RTPS messages, metadata and payloads encrypted, with read and write access control
// on every topic.
std::string governance_xml(int domain);

// One identity's grant on `domain`: a component publishes the topics it owns and its status and
// reads topics_read_by(); the tools and the bridge read every topic of the robot; everything else is denied.
std::string permissions_xml(const std::string& identity, const std::string& robot, int domain,
                            const std::string& not_before, const std::string& not_after);

}  // namespace facetrack::app
