//! Inputs of the dhp-core fuzz targets, decoded from libFuzzer's bytes.
//!
//! Each input type reads its fields front to back through [`Reader`], one byte for a
//! tag or a length and a few for a number, so the format is easy to state and
//! [`Writer`] can encode the hand-written seeds (`examples/write_seeds.rs`) exactly.
//! Running out of bytes reads zeros: every byte string decodes to some input.
//!
//! Numbers ([`Reader::num`]) are drawn from a mix meant for numerics code: small
//! integers, "nice" decimals over 40 orders of magnitude, the special values (NaN,
//! ±inf, ±0, the extremes of f64), and raw bit patterns.

use arbitrary::{Arbitrary, Unstructured};

/// The special values a number tag 2 selects.
pub const SPECIALS: [f64; 12] = [
    0.0,
    -0.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e300,
    -1e300,
    1.0,
];

/// Reads tags, lengths and numbers from the front of libFuzzer's bytes.
pub struct Reader<'a, 'b> {
    u: &'b mut Unstructured<'a>,
}

impl<'a, 'b> Reader<'a, 'b> {
    pub fn new(u: &'b mut Unstructured<'a>) -> Self {
        Reader { u }
    }

    fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut b = [0u8; N];
        // Zero-fills whatever the input no longer has.
        let _ = self.u.fill_buffer(&mut b);
        b
    }

    pub fn u8(&mut self) -> u8 {
        self.bytes::<1>()[0]
    }

    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.bytes::<2>())
    }

    /// A length in `0..=max`.
    pub fn len(&mut self, max: usize) -> usize {
        self.u8() as usize % (max + 1)
    }

    pub fn flag(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// A number: tag byte, then its payload (see [`Writer::num`] for the layout).
    pub fn num(&mut self) -> f64 {
        match self.u8() % 8 {
            0 => self.u8() as i8 as f64,
            1 => {
                let m = i16::from_le_bytes(self.bytes::<2>()) as f64;
                m * pow10(self.u8())
            }
            2 => SPECIALS[self.u8() as usize % SPECIALS.len()],
            3 => f64::from_bits(u64::from_le_bytes(self.bytes::<8>())),
            _ => {
                let m = self.u16() as f64;
                m * pow10(self.u8())
            }
        }
    }

    pub fn nums(&mut self, max: usize) -> Vec<f64> {
        let n = self.len(max);
        (0..n).map(|_| self.num()).collect()
    }

    pub fn is_empty(&self) -> bool {
        self.u.is_empty()
    }
}

/// `10^(e % 41 - 20)`.
fn pow10(e: u8) -> f64 {
    10f64.powi((e % 41) as i32 - 20)
}

/// The inverse of [`Reader`], for writing seeds.
#[derive(Default)]
pub struct Writer {
    pub out: Vec<u8>,
}

impl Writer {
    pub fn u8(&mut self, v: u8) {
        self.out.push(v);
    }
    pub fn u16(&mut self, v: u16) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    pub fn len(&mut self, n: usize) {
        self.u8(u8::try_from(n).expect("lengths fit a byte"));
    }
    pub fn flag(&mut self, b: bool) {
        self.u8(b as u8);
    }
    /// Small integers as tag 0 (2 bytes), the specials as tag 2 (2 bytes), decimals
    /// `m · 10^e` with `m < 65536` as tag 4 (4 bytes), anything else as raw bits (9 bytes).
    pub fn num(&mut self, v: f64) {
        if v.fract() == 0.0 && (-128.0..=127.0).contains(&v) && !(v == 0.0 && v.is_sign_negative())
        {
            self.u8(0);
            self.u8(v as i8 as u8);
            return;
        }
        if let Some(i) = SPECIALS
            .iter()
            .position(|s| s.to_bits() == v.to_bits() || (s.is_nan() && v.is_nan()))
        {
            self.u8(2);
            self.u8(i as u8);
            return;
        }
        if v > 0.0 {
            for e in 0..41u8 {
                let m = v / pow10(e);
                if m.fract() == 0.0 && m < 65536.0 && m * pow10(e) == v {
                    self.u8(4);
                    self.u16(m as u16);
                    self.u8(e);
                    return;
                }
            }
        }
        self.u8(3);
        self.out.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn nums(&mut self, v: &[f64]) {
        self.len(v.len());
        for &x in v {
            self.num(x);
        }
    }
}

/// Decoding and encoding of one fuzz input type.
pub trait Codec: Sized {
    fn read(r: &mut Reader) -> Self;
    fn write(&self, w: &mut Writer);

    fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        self.write(&mut w);
        w.out
    }
}

macro_rules! arbitrary_via_codec {
    ($($t:ty),*) => {$(
        impl<'a> Arbitrary<'a> for $t {
            fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
                Ok(<$t as Codec>::read(&mut Reader::new(u)))
            }
        }
    )*};
}

pub mod cycle;
pub mod map;
pub mod search;

arbitrary_via_codec!(map::MapInput, search::SearchInput, cycle::CycleInput);
