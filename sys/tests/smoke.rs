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
fn the_header_version_is_the_library_version() {
    // VERSION comes from the headers found at build time; the library loaded at run time
    // reports its own. They differ when headers and library come from different installs.
    // SAFETY: a null config string is allowed; the device is released exactly once.
    let runtime = unsafe {
        let device = rtcNewDevice(std::ptr::null());
        assert!(!device.is_null());
        let part = |p| rtcGetDeviceProperty(device, p);
        let v = [
            part(RTCDeviceProperty::RTC_DEVICE_PROPERTY_VERSION_MAJOR),
            part(RTCDeviceProperty::RTC_DEVICE_PROPERTY_VERSION_MINOR),
            part(RTCDeviceProperty::RTC_DEVICE_PROPERTY_VERSION_PATCH),
        ];
        rtcReleaseDevice(device);
        v
    };
    assert_eq!(VERSION, format!("{}.{}.{}", runtime[0], runtime[1], runtime[2]));
}
