//! `dener::Error`: a failed call's status code and message.
use dener_sys as sys;
use std::ffi::CStr;
use std::fmt;
use std::os::raw::c_char;

/// A failed dener call: the `dener_status` code (a negative `DENER_ERR_*` of dener.h) and the
/// library's message, which names the C function and the offending field or buffer.
///
/// Errors the binding finds before calling the library (a mismatched ABI, a path with a NUL
/// byte) use the status that fits them and a message of their own.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    status: sys::dener_status,
    message: String,
}

/// `Result<T, dener::Error>`.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn new(status: sys::dener_status, message: impl Into<String>) -> Error {
        Error { status, message: message.into() }
    }

    /// The error of the libdener call that just returned `status`, with dener_last_error()'s
    /// message. Must be called before any other dener call on this thread (which would replace
    /// the message).
    pub(crate) fn last(status: sys::dener_status) -> Error {
        Error::from_c(status, unsafe { sys::dener_last_error() })
    }

    /// The same for a libdener_render call, whose message is in dener_render_last_error().
    #[cfg(feature = "render")]
    pub(crate) fn last_render(status: sys::dener_status) -> Error {
        Error::from_c(status, unsafe { sys::dener_render_last_error() })
    }

    fn from_c(status: sys::dener_status, message: *const c_char) -> Error {
        // Never NULL by contract; checked anyway, because reading NULL would be undefined.
        let message = if message.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned()
        };
        Error { status, message }
    }

    /// The status code, e.g. `dener_sys::DENER_ERR_INVALID_ARGUMENT` (-1).
    pub fn status(&self) -> i32 {
        self.status
    }

    /// The status's constant name, e.g. `"DENER_ERR_INVALID_ARGUMENT"` (dener_status_name).
    pub fn status_name(&self) -> &'static str {
        // dener_status_name returns a constant string (never NULL) for every value.
        let name = unsafe { sys::dener_status_name(self.status) };
        if name.is_null() {
            return "DENER_ERR_UNKNOWN";
        }
        unsafe { CStr::from_ptr(name) }.to_str().unwrap_or("DENER_ERR_UNKNOWN")
    }

    /// The message (may be empty).
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.message.is_empty() {
            f.write_str(self.status_name())
        } else {
            write!(f, "{}: {}", self.status_name(), self.message)
        }
    }
}

impl std::error::Error for Error {}

/// `Ok(())` for DENER_OK, else the error with dener_last_error()'s message.
pub(crate) fn check(status: sys::dener_status) -> Result<()> {
    if status == sys::DENER_OK {
        Ok(())
    } else {
        Err(Error::last(status))
    }
}

#[cfg(feature = "render")]
pub(crate) fn check_render(status: sys::dener_status) -> Result<()> {
    if status == sys::DENER_OK {
        Ok(())
    } else {
        Err(Error::last_render(status))
    }
}
