// The uplink end-to-end firmware path (test builds with -DLXG_FW_UPLINK_DEMO=SECONDS only):
// see uplink_demo.cpp.
#pragma once

namespace lxg::fw {

class SelfCheck;

#if defined(LXG_FW_UPLINK_DEMO)
void uplink_demo(SelfCheck& checks);
#endif

}  // namespace lxg::fw
