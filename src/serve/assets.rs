//! The page's files, embedded in the binary: `GET /` is `index.html`, every other file is
//! served under its own name from this table only (there is no file system access, so no path
//! can reach outside it). Plain ES modules, no build step, nothing from the network.

/// One embedded file.
#[derive(Clone, Copy, Debug)]
pub struct Asset {
    /// Its URL path.
    pub path: &'static str,
    /// Its media type.
    pub mime: &'static str,
    /// Its content.
    pub bytes: &'static [u8],
}

/// The content security policy of every page file: nothing but this server.
pub const CSP: &str = "default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'";

macro_rules! asset {
    ($path:literal, $file:literal, $mime:literal) => {
        Asset { path: $path, mime: $mime, bytes: include_bytes!(concat!("web/", $file)) }
    };
}

/// Every file of the page.
pub const ASSETS: &[Asset] = &[
    asset!("/", "index.html", "text/html; charset=utf-8"),
    asset!("/index.html", "index.html", "text/html; charset=utf-8"),
    asset!("/style.css", "style.css", "text/css; charset=utf-8"),
    asset!("/app.js", "app.js", "text/javascript; charset=utf-8"),
    asset!("/geom.js", "geom.js", "text/javascript; charset=utf-8"),
    asset!("/session.js", "session.js", "text/javascript; charset=utf-8"),
    asset!("/draw.js", "draw.js", "text/javascript; charset=utf-8"),
    asset!("/favicon.svg", "favicon.svg", "image/svg+xml"),
];

/// The file at `path`, if it is one of [`ASSETS`].
pub fn get(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_listed_paths_are_served() {
        assert!(super::get("/").is_some());
        for p in [
            "/../Cargo.toml",
            "/app.js/../../src/lib.rs",
            "//etc/passwd",
            "/%2e%2e/Cargo.toml",
            "",
            "/web/app.js",
        ] {
            assert!(super::get(p).is_none(), "{p}");
        }
    }
}
