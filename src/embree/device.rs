//! The Embree device and its error reporting.

use embree3_sys as sys;
use std::ffi::{c_char, c_void, CStr};
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::Mutex;

/// An error Embree reported: its code and the message its error callback gave.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("Embree error {code}: {message}")]
pub struct Error {
    pub code: String,
    pub message: String,
}

/// Where the error callback leaves the first message it receives.
#[derive(Default)]
struct ErrorSlot(Mutex<Option<Error>>);

/// What the memory monitor keeps: the bytes Embree holds now, the most it has held, and
/// the most it may hold (an allocation beyond is refused: the API call fails with
/// `RTC_ERROR_OUT_OF_MEMORY` instead of the process running out).
struct Memory {
    now: AtomicI64,
    peak: AtomicI64,
    limit: AtomicI64,
}

/// Embree's memory monitor: counts each allocation (`bytes > 0`) and release (`bytes < 0`),
/// refusing an allocation that would pass the limit (then not counting it). Atomic adds
/// only: it cannot unwind into C, and it may run on many threads at once.
unsafe extern "C" fn on_memory(user: *mut c_void, bytes: isize, _post: bool) -> bool {
    // SAFETY: `user` is the `Memory` registered in `Device::with_config`, alive while the
    // device is.
    let memory = unsafe { &*(user as *const Memory) };
    let bytes = bytes as i64;
    let now = memory.now.fetch_add(bytes, Ordering::Relaxed) + bytes;
    if bytes > 0 && now > memory.limit.load(Ordering::Relaxed) {
        memory.now.fetch_sub(bytes, Ordering::Relaxed);
        return false;
    }
    memory.peak.fetch_max(now, Ordering::Relaxed);
    true
}

/// An `RTCDevice`, released on drop. Geometries and scenes made from it keep their own
/// reference to it (Embree reference-counts devices), so it may be dropped before them.
pub struct Device {
    raw: sys::RTCDevice,
    // Boxed so their addresses, handed to Embree as the callbacks' user pointers, are stable.
    errors: Box<ErrorSlot>,
    memory: Box<Memory>,
}

// SAFETY: Embree devices are thread-safe (its API documents concurrent use of a device);
// the error slot is behind a Mutex, the memory counters are atomics.
unsafe impl Send for Device {}
// SAFETY: as above.
unsafe impl Sync for Device {}

/// Embree's error callback: stores the first error in the slot. It only locks a mutex
/// and copies a string, so it cannot unwind into C; a poisoned mutex is still written.
unsafe extern "C" fn on_error(user: *mut c_void, code: sys::RTCError, message: *const c_char) {
    // SAFETY: `user` is the `ErrorSlot` registered in `Device::new`, alive while the
    // device is; `message` is a NUL-terminated string Embree owns for this call.
    let (slot, message) = unsafe {
        let message = if message.is_null() {
            String::new()
        } else {
            CStr::from_ptr(message).to_string_lossy().into_owned()
        };
        (&*(user as *const ErrorSlot), message)
    };
    let mut first = slot.0.lock().unwrap_or_else(|e| e.into_inner());
    first.get_or_insert(Error { code: code_name(code), message });
}

/// The name of an `RTCError` code; a value the header does not list (C may pass any
/// integer) is shown as its number.
fn code_name(code: sys::RTCError) -> String {
    let name = match code {
        sys::RTCError::RTC_ERROR_NONE => "RTC_ERROR_NONE",
        sys::RTCError::RTC_ERROR_UNKNOWN => "RTC_ERROR_UNKNOWN",
        sys::RTCError::RTC_ERROR_INVALID_ARGUMENT => "RTC_ERROR_INVALID_ARGUMENT",
        sys::RTCError::RTC_ERROR_INVALID_OPERATION => "RTC_ERROR_INVALID_OPERATION",
        sys::RTCError::RTC_ERROR_OUT_OF_MEMORY => "RTC_ERROR_OUT_OF_MEMORY",
        sys::RTCError::RTC_ERROR_UNSUPPORTED_CPU => "RTC_ERROR_UNSUPPORTED_CPU",
        sys::RTCError::RTC_ERROR_CANCELLED => "RTC_ERROR_CANCELLED",
        other => return format!("RTC_ERROR({})", other.0),
    };
    name.to_string()
}

impl Device {
    /// Creates a device with Embree's default configuration.
    pub fn new() -> Result<Device, Error> {
        Device::with_config("")
    }

    /// Creates a device with an Embree configuration string such as `"threads=2"`.
    pub fn with_config(config: &str) -> Result<Device, Error> {
        let config = std::ffi::CString::new(config).map_err(|_| Error {
            code: "RTC_ERROR_INVALID_ARGUMENT".to_string(),
            message: "the configuration string contains a NUL byte".to_string(),
        })?;
        // SAFETY: `config` is a NUL-terminated string alive for the call.
        let raw = unsafe { sys::rtcNewDevice(config.as_ptr()) };
        if raw.is_null() {
            // SAFETY: rtcGetDeviceError accepts a null device and returns the thread's error.
            let code = unsafe { sys::rtcGetDeviceError(std::ptr::null_mut()) };
            return Err(Error {
                code: code_name(code),
                message: format!(
                    "rtcNewDevice({config:?}) failed (a bad configuration or an unsupported CPU)"
                ),
            });
        }
        let errors = Box::<ErrorSlot>::default();
        let memory = Box::new(Memory {
            now: AtomicI64::new(0),
            peak: AtomicI64::new(0),
            limit: AtomicI64::new(i64::MAX),
        });
        // SAFETY: `raw` is a live device; the slot and the counters outlive it because `Drop`
        // detaches the callbacks and releases the device before the boxes are freed.
        unsafe {
            sys::rtcSetDeviceErrorFunction(raw, Some(on_error), &*errors as *const ErrorSlot as *mut c_void);
            sys::rtcSetDeviceMemoryMonitorFunction(
                raw,
                Some(on_memory),
                &*memory as *const Memory as *mut c_void,
            );
        }
        Ok(Device { raw, errors, memory })
    }

    /// Refuses Embree allocations that would make it hold more than `bytes` in all (its
    /// build then fails with `RTC_ERROR_OUT_OF_MEMORY`).
    pub fn set_memory_limit(&self, bytes: u64) {
        self.memory.limit.store(bytes.min(i64::MAX as u64) as i64, Ordering::Relaxed);
    }

    /// The most memory Embree's objects of this device have held at once, in bytes (what
    /// its memory monitor reports: its structures and their build's temporary memory).
    pub fn memory_peak(&self) -> u64 {
        self.memory.peak.load(Ordering::Relaxed).max(0) as u64
    }

    /// The handle, for the other parts of this module.
    pub(super) fn raw(&self) -> sys::RTCDevice {
        self.raw
    }

    /// Returns the first error Embree reported since the last check, if any.
    pub fn check(&self) -> Result<(), Error> {
        // SAFETY: `raw` is a live device.
        let code = unsafe { sys::rtcGetDeviceError(self.raw) };
        let reported = self.errors.0.lock().unwrap_or_else(|e| e.into_inner()).take();
        match (reported, code) {
            (Some(e), _) => Err(e),
            (None, sys::RTCError::RTC_ERROR_NONE) => Ok(()),
            (None, code) => Err(Error { code: code_name(code), message: "no message".to_string() }),
        }
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: `raw` is live and released once. Detach the callback first: scenes may
        // still hold the device, and the slot is freed with `self`.
        unsafe {
            sys::rtcSetDeviceErrorFunction(self.raw, None, std::ptr::null_mut());
            sys::rtcSetDeviceMemoryMonitorFunction(self.raw, None, std::ptr::null_mut());
            sys::rtcReleaseDevice(self.raw);
        }
    }
}
