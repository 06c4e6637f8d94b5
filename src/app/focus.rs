//! Keyboard focus for the window. winit's `focus_window` asks the window
//! manager (`_NET_ACTIVE_WINDOW`); on an X server without one (a bare Xvfb,
//! a kiosk) nobody answers, the focus stays on the root, and keys never reach
//! the app. So on X11 the focus is also set directly (`SetInputFocus`), on
//! the first frame (once the window is mapped) and on every click in the scene.

use winit::raw_window_handle::{HasWindowHandle as _, RawWindowHandle};
use winit::window::Window;

/// Asks for the keyboard focus, through the window manager and, on X11, directly.
pub struct FocusRequester {
    #[cfg(target_os = "linux")]
    x11: Option<(x11rb::rust_connection::RustConnection, u32)>,
}

impl FocusRequester {
    /// A requester for `window`; on X11 it opens its own connection to the server.
    pub fn new(window: &Window) -> Self {
        let x11_window = match window.window_handle().map(|handle| handle.as_raw()) {
            Ok(RawWindowHandle::Xlib(handle)) => u32::try_from(handle.window).ok(),
            Ok(RawWindowHandle::Xcb(handle)) => Some(handle.window.get()),
            _ => None,
        };
        #[cfg(target_os = "linux")]
        {
            let x11 = x11_window.and_then(|id| {
                x11rb::connect(None)
                    .map_err(|error| log::debug!("no X connection for the focus: {error}"))
                    .ok()
                    .map(|(connection, _)| (connection, id))
            });
            Self { x11 }
        }
        #[cfg(not(target_os = "linux"))]
        {
            let _ = x11_window;
            Self {}
        }
    }

    /// Asks for the focus now.
    pub fn request(&self, window: &Window) {
        window.focus_window();
        #[cfg(target_os = "linux")]
        if let Some((connection, id)) = &self.x11 {
            use x11rb::connection::Connection as _;
            use x11rb::protocol::xproto::{ConnectionExt as _, InputFocus};
            let result = connection
                .set_input_focus(InputFocus::PARENT, *id, x11rb::CURRENT_TIME)
                .map_err(|error| error.to_string())
                .and_then(|cookie| cookie.check().map_err(|error| error.to_string()));
            // A window that is not mapped yet refuses (BadMatch); the next request succeeds.
            if let Err(error) = result {
                log::debug!("X SetInputFocus: {error}");
            }
            connection.flush().ok();
        }
    }
}
