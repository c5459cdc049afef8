// Strict UTF-8 over the platform's WHATWG codecs, accepting exactly what Rust's
// `core::str::from_utf8` accepts: a fatal decoder rejects overlong forms, surrogates (ED A0..BF),
// code points past U+10FFFF and truncated sequences, and `ignoreBOM` keeps a leading EF BB BF as
// U+FEFF instead of stripping it (Rust keeps it too). The encoder is checked for lone surrogates
// first, because `TextEncoder` would silently write them as U+FFFD.
//
// The codec's tsconfig has no DOM or Node types (nothing environment-specific may creep in), so
// the two globals are declared here with exactly the members used; both exist in every browser
// and in Node ≥ 11.

declare const TextDecoder: new (
  label: 'utf-8',
  options: { fatal: boolean; ignoreBOM: boolean },
) => { decode(input: Uint8Array): string };
declare const TextEncoder: new () => { encode(input: string): Uint8Array };

const decoder = new TextDecoder('utf-8', { fatal: true, ignoreBOM: true });
const encoder = new TextEncoder();
/** A UTF-16 code unit of a surrogate that is not half of a pair (a `u`-flag regex sees pairs as one). */
const LONE_SURROGATE = /\p{Cs}/u;

/** Decode strict UTF-8; `null` when the bytes are not UTF-8. */
export function decodeUtf8(bytes: Uint8Array): string | null {
  try {
    return decoder.decode(bytes);
  } catch {
    // A fatal TextDecoder throws a TypeError on the first ill-formed sequence: that is the
    // expected "not UTF-8" answer, which callers turn into DecodeError('BAD_UTF8').
    return null;
  }
}

/** The UTF-8 bytes of a string; `null` if it holds a lone surrogate (not representable). */
export function encodeUtf8(s: string): Uint8Array | null {
  if (LONE_SURROGATE.test(s)) return null;
  return encoder.encode(s);
}
