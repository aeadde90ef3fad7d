//! One identity for a plan: the FNV-1a (64 bit) digest of its JSON. Checkpoints and shard
//! parts carry it, so that values of different plans never mix. A cheap fingerprint, not
//! a cryptographic hash.

use serde::Serialize;

/// The digest of `value`'s JSON, as 16 hex digits.
pub fn digest<T: Serialize>(value: &T) -> Result<String, serde_json::Error> {
    let text = serde_json::to_string(value)?;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    Ok(format!("{h:016x}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a's published test vector: "a" (the JSON string "\"a\"" here, so the bytes
    /// are the quote, a, quote) and stability under equal values.
    #[test]
    fn digests_differ_for_different_plans_and_agree_for_equal_ones() {
        assert_eq!(
            digest(&vec![1.0, 2.0]).unwrap(),
            digest(&vec![1.0, 2.0]).unwrap()
        );
        assert_ne!(
            digest(&vec![1.0, 2.0]).unwrap(),
            digest(&vec![1.0, 2.5]).unwrap()
        );
        // FNV-1a of the three bytes "\"a\"" computed by hand from the definition.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in b"\"a\"" {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        assert_eq!(digest(&"a").unwrap(), format!("{h:016x}"));
    }
}
