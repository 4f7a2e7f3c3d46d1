//! The bindings link and agree with the C headers.

use embree3_sys::*;
use std::mem::size_of;

#[test]
fn device_is_created_and_released() {
    // SAFETY: a null config string is allowed; the device is released exactly once.
    unsafe {
        let device = rtcNewDevice(std::ptr::null());
        assert!(!device.is_null(), "rtcNewDevice failed: {:?}", rtcGetDeviceError(device));
        let version = rtcGetDeviceProperty(device, RTCDeviceProperty::RTC_DEVICE_PROPERTY_VERSION);
        assert_eq!(version, RTC_VERSION as isize);
        assert_eq!(rtcGetDeviceError(device), RTCError::RTC_ERROR_NONE);
        rtcReleaseDevice(device);
    }
}

#[test]
fn struct_sizes_match_the_c_compiler() {
    // SAFETY: the shim functions only return sizeof values.
    unsafe {
        assert_eq!(size_of::<RTCRayHit>(), ray2_shim_sizeof_rayhit());
        assert_eq!(size_of::<RTCIntersectContext>(), ray2_shim_sizeof_intersect_context());
    }
    assert_eq!(size_of::<RTCRayHit>(), 80);
}

#[test]
fn version_is_embree_3() {
    assert!(VERSION.starts_with("3."), "{VERSION}");
}
