//! Entropy coding of integer streams: adaptive binary contexts on a range coder.
//!
//! An integer r is binarized as: a zero flag, a sign, a unary prefix of |r| − 1 up to
//! [`UNARY`] bins, then an Exp-Golomb escape for the rest. Every bin but the escape's
//! mantissa has its own adaptive probability, and the flags and the unary bins are chosen
//! by a context from the previous value's magnitude, so runs of zeros and slowly varying
//! magnitudes cost little. Probabilities adapt fast at first (their update shift grows
//! with use from 1 to 6), so short streams need no side information. The arithmetic
//! coding itself is `constriction`'s range coder with 16-bit probabilities.

use std::borrow::Borrow;
use std::num::NonZeroU32;

use constriction::stream::model::{DecoderModel, EncoderModel, EntropyModel};
use constriction::stream::queue::{DefaultRangeDecoder, DefaultRangeEncoder};
use constriction::stream::{Decode, Encode};

/// Probability precision in bits.
const PRECISION: usize = 16;
const ONE: u32 = 1 << PRECISION;
/// Unary bins before the Exp-Golomb escape.
pub const UNARY: usize = 14;
/// Largest Exp-Golomb exponent accepted by the decoder (values stay below 2⁶²).
const MAX_EXPONENT: usize = 62;

/// An adaptive binary probability: P(false) = p0 / 2¹⁶.
#[derive(Clone, Copy, Debug)]
struct Bit {
    p0: u32,
    uses: u8,
}

impl Bit {
    const NEW: Bit = Bit { p0: ONE / 2, uses: 0 };

    /// Moves the probability towards `bit`, fast at first, then slower.
    fn update(&mut self, bit: bool) {
        let shift = 1 + u32::from(self.uses / 4).min(5);
        self.uses = self.uses.saturating_add(1);
        if bit {
            self.p0 -= self.p0 >> shift;
        } else {
            self.p0 += (ONE - self.p0) >> shift;
        }
        self.p0 = self.p0.clamp(64, ONE - 64);
    }
}

/// A binary entropy model with a fixed P(false), as `constriction` needs it.
#[derive(Clone, Copy, Debug)]
struct Binary(u32);

impl EntropyModel<PRECISION> for Binary {
    type Symbol = bool;
    type Probability = u32;
}

/// `p` as a non-zero probability; `p` is in `[64, 2¹⁶ − 64]` by construction.
fn nonzero(p: u32) -> NonZeroU32 {
    NonZeroU32::new(p).unwrap_or(NonZeroU32::MIN)
}

impl EncoderModel<PRECISION> for Binary {
    fn left_cumulative_and_probability(&self, symbol: impl Borrow<bool>) -> Option<(u32, NonZeroU32)> {
        Some(if *symbol.borrow() {
            (self.0, nonzero(ONE - self.0))
        } else {
            (0, nonzero(self.0))
        })
    }
}

impl DecoderModel<PRECISION> for Binary {
    fn quantile_function(&self, quantile: u32) -> (bool, u32, NonZeroU32) {
        if quantile < self.0 {
            (false, 0, nonzero(self.0))
        } else {
            (true, self.0, nonzero(ONE - self.0))
        }
    }
}

/// Adaptive contexts of one integer stream.
#[derive(Clone, Debug)]
struct Contexts {
    zero: [Bit; 3],
    sign: [Bit; 3],
    unary: [[Bit; UNARY]; 3],
    exponent: [Bit; MAX_EXPONENT + 1],
    previous: u64,
}

impl Contexts {
    fn new() -> Contexts {
        Contexts {
            zero: [Bit::NEW; 3],
            sign: [Bit::NEW; 3],
            unary: [[Bit::NEW; UNARY]; 3],
            exponent: [Bit::NEW; MAX_EXPONENT + 1],
            previous: 0,
        }
    }

    /// Context from the previous value's magnitude: 0, small (≤ 2), larger.
    fn context(&self) -> usize {
        match self.previous {
            0 => 0,
            1..=2 => 1,
            _ => 2,
        }
    }
}

/// Something that codes one binary decision with a given model.
trait BitCoder {
    /// Codes `bit` (encoder) or returns the decoded bit (decoder; `bit` is ignored).
    fn code(&mut self, bit: bool, model: &mut Bit) -> Result<bool, String>;
    /// Codes `bit` with probability ½.
    fn bypass(&mut self, bit: bool) -> Result<bool, String>;
}

struct Encoder(DefaultRangeEncoder);

impl BitCoder for Encoder {
    fn code(&mut self, bit: bool, model: &mut Bit) -> Result<bool, String> {
        self.0
            .encode_symbol(bit, Binary(model.p0))
            .map_err(|e| e.to_string())?;
        model.update(bit);
        Ok(bit)
    }
    fn bypass(&mut self, bit: bool) -> Result<bool, String> {
        self.0
            .encode_symbol(bit, Binary(ONE / 2))
            .map_err(|e| e.to_string())?;
        Ok(bit)
    }
}

struct Decoder(DefaultRangeDecoder);

impl BitCoder for Decoder {
    fn code(&mut self, _: bool, model: &mut Bit) -> Result<bool, String> {
        let bit = self
            .0
            .decode_symbol(Binary(model.p0))
            .map_err(|e| e.to_string())?;
        model.update(bit);
        Ok(bit)
    }
    fn bypass(&mut self, _: bool) -> Result<bool, String> {
        self.0.decode_symbol(Binary(ONE / 2)).map_err(|e| e.to_string())
    }
}

/// Codes one integer `r` (ignored when decoding) with the binarization of the module.
fn code_int(coder: &mut impl BitCoder, ctx: &mut Contexts, r: i64) -> Result<i64, String> {
    let c = ctx.context();
    let nonzero_value = coder.code(r != 0, &mut ctx.zero[c])?;
    if !nonzero_value {
        ctx.previous = 0;
        return Ok(0);
    }
    let negative = coder.code(r < 0, &mut ctx.sign[c])?;
    let m = r.unsigned_abs().wrapping_sub(1);
    let mut decoded = 0u64;
    let mut escaped = true;
    for i in 0..UNARY {
        if coder.code(m > i as u64, &mut ctx.unary[c][i])? {
            decoded = i as u64 + 1;
        } else {
            decoded = i as u64;
            escaped = false;
            break;
        }
    }
    if escaped {
        // Exp-Golomb (order 0) of e = m − UNARY: v = e + 1 has `bits` bits.
        let v = m.wrapping_sub(UNARY as u64).wrapping_add(1);
        let bits = (64 - v.leading_zeros()) as usize;
        let mut n = 0;
        loop {
            if n > MAX_EXPONENT {
                return Err("integer escape longer than 62 bits".into());
            }
            if !coder.code(n + 1 < bits, &mut ctx.exponent[n])? {
                break;
            }
            n += 1;
        }
        let mut value = 1u64;
        for b in (0..n).rev() {
            value = (value << 1) | u64::from(coder.bypass((v >> b) & 1 == 1)?);
        }
        decoded = value - 1 + UNARY as u64;
    }
    ctx.previous = decoded + 1;
    let magnitude = i64::try_from(decoded + 1).map_err(|_| "integer out of range".to_string())?;
    Ok(if negative { -magnitude } else { magnitude })
}

/// Entropy-codes `values` (each of magnitude below 2⁶²) into bytes.
pub fn encode_ints(values: &[i64]) -> Vec<u8> {
    let mut coder = Encoder(DefaultRangeEncoder::new());
    let mut ctx = Contexts::new();
    for &v in values {
        // Encoding into a growable vector cannot fail.
        let _ = code_int(&mut coder, &mut ctx, v);
    }
    let words = coder.0.into_compressed().unwrap_or_default();
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// Decodes `count` integers from `bytes` (as written by [`encode_ints`]).
///
/// # Errors
/// A message when `bytes` is not a whole number of 32-bit words or does not decode.
pub fn decode_ints(bytes: &[u8], count: usize) -> Result<Vec<i64>, String> {
    if bytes.len() % 4 != 0 {
        return Err(format!(
            "coded stream of {} bytes is not whole 32-bit words",
            bytes.len()
        ));
    }
    // Every value costs at least one binary decision of probability at most 1 − 2⁻¹⁰,
    // i.e. more than 1/5700 bit, so a short stream cannot announce a huge count.
    if count / 6000 > bytes.len() + 8 {
        return Err(format!("{} bytes cannot hold {count} values", bytes.len()));
    }
    let words: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let mut coder = Decoder(DefaultRangeDecoder::from_compressed(words).map_err(|e| format!("{e:?}"))?);
    let mut ctx = Contexts::new();
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        out.push(code_int(&mut coder, &mut ctx, 0)?);
    }
    Ok(out)
}
