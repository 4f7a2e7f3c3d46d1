/* Real symbols for Embree's force-inline header helpers, so Rust can call them. */
#include "wrapper.h"

void ray2_shim_init_intersect_context(struct RTCIntersectContext* context)
{
  rtcInitIntersectContext(context);
}

size_t ray2_shim_sizeof_rayhit(void) { return sizeof(struct RTCRayHit); }

size_t ray2_shim_sizeof_intersect_context(void) { return sizeof(struct RTCIntersectContext); }
