//! A stable 64-bit hash (FNV-1a) for fingerprints that tie a saved roadmap to the C-space it was
//! built on. Unlike std's `DefaultHasher` it is fixed by its definition: the same bytes give the
//! same value in every run, build and platform. Numbers are fed as little-endian bit patterns.

/// FNV-1a, 64 bit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fnv64(u64);

impl Fnv64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    pub fn new() -> Self {
        Self(Self::OFFSET)
    }

    pub fn write_bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    pub fn write_u64(&mut self, v: u64) {
        self.write_bytes(&v.to_le_bytes());
    }

    /// The bit pattern, with -0.0 folded onto 0.0.
    pub fn write_f64(&mut self, v: f64) {
        self.write_u64(if v == 0.0 { 0 } else { v.to_bits() });
    }

    /// Length-prefixed, so that ("ab", "c") and ("a", "bc") differ.
    pub fn write_str(&mut self, s: &str) {
        self.write_u64(s.len() as u64);
        self.write_bytes(s.as_bytes());
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_fnv1a_values() {
        // reference values of the FNV-1a 64 definition
        let h = |s: &[u8]| {
            let mut f = Fnv64::new();
            f.write_bytes(s);
            f.finish()
        };
        assert_eq!(h(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(h(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(h(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
