// Fast DDS's own log, routed to stderr (internal to common/dds).
#pragma once

namespace tonus::dds {

// Once per process: Fast DDS errors (all categories) and the shared-memory transport's warnings
// (a port declared dead and regenerated: samples queued on it were dropped, reliable repairs
// must resend them) go to stderr as one line each, "[fastdds] <kind> <category>: <message>".
// Other warnings stay off: several are routine (e.g. locators it cannot use).
void InstallFastDdsLogOnce();

}  // namespace tonus::dds
