/* The headers bindgen reads: Embree's API plus ray2's shim of its force-inline helpers. */
#include <embree3/rtcore.h>

/* rtcInitIntersectContext is RTC_FORCEINLINE in the header, so no symbol exists for it:
 * shim.c compiles it into a real function. */
void ray2_shim_init_intersect_context(struct RTCIntersectContext* context);

/* sizeof of the structs Rust passes to Embree, as the C compiler sees them (for tests). */
size_t ray2_shim_sizeof_rayhit(void);
size_t ray2_shim_sizeof_intersect_context(void);
