// The two error types of the codec (mirror of shared-proto/rust/src/error.rs). Decoders throw
// only DecodeError; encoders throw only EncodeError.

import {
  ERR_BAD_MESSAGE,
  ERR_BAD_NAME,
  ERR_OVERSIZE,
  ERR_UNKNOWN_TYPE,
  ERR_VERSION_MISMATCH,
} from './consts.generated';

/** Every decode defect, by the name the golden vectors use (SPEC §9). */
export const DECODE_ERROR_KINDS = [
  'TRUNCATED',
  'TRAILING_BYTES',
  'OVERSIZE',
  'UNKNOWN_TYPE',
  'VERSION_MISMATCH',
  'BAD_BOOL',
  'RESERVED_BITS',
  'BAD_VALUE',
  'BAD_COUNT',
  'BAD_ORDER',
  'GOLOMB_TOO_LONG',
  'NONZERO_PADDING',
  'BAD_UTF8',
  'BAD_NAME',
] as const;

export type DecodeErrorKind = (typeof DECODE_ERROR_KINDS)[number];

/** The SPEC §5 code sent back in `Error` for a decode defect. */
export function errorCode(kind: DecodeErrorKind): number {
  switch (kind) {
    case 'OVERSIZE':
      return ERR_OVERSIZE;
    case 'UNKNOWN_TYPE':
      return ERR_UNKNOWN_TYPE;
    case 'VERSION_MISMATCH':
      return ERR_VERSION_MISMATCH;
    case 'BAD_NAME':
      return ERR_BAD_NAME;
    default:
      return ERR_BAD_MESSAGE;
  }
}

export function isDecodeErrorKind(s: string): s is DecodeErrorKind {
  return (DECODE_ERROR_KINDS as readonly string[]).includes(s);
}

/** Why bytes did not decode: `kind` names the defect, `code` is its SPEC §5 error code. */
export class DecodeError extends Error {
  readonly kind: DecodeErrorKind;
  readonly code: number;

  constructor(kind: DecodeErrorKind) {
    super(`kappa-proto: ${kind}`);
    this.name = 'DecodeError';
    this.kind = kind;
    this.code = errorCode(kind);
  }
}

export type EncodeErrorKind = 'BUFFER_TOO_SMALL' | 'TOO_LARGE' | 'INVALID';

/**
 * Why a message did not encode. `INVALID` carries the decode error the decoder would give for
 * the offending field (`invalid`).
 */
export class EncodeError extends Error {
  readonly kind: EncodeErrorKind;
  readonly invalid: DecodeErrorKind | null;

  constructor(kind: EncodeErrorKind, invalid: DecodeErrorKind | null = null) {
    super(`kappa-proto: cannot encode: ${kind}${invalid === null ? '' : ` (${invalid})`}`);
    this.name = 'EncodeError';
    this.kind = kind;
    this.invalid = invalid;
  }
}

/** An `INVALID` encode error naming the decoder's error. */
export function invalid(kind: DecodeErrorKind): EncodeError {
  return new EncodeError('INVALID', kind);
}
