/**
 * Frames of the WebTransport control stream (SPEC §1.1), the mirror of the Rust codec's
 * `kappa_proto::framing`: `len: u16` little-endian, then `len` bytes, one message. `frame`
 * encodes one; `FrameReader` reassembles them from a stream's chunks, refusing a length above
 * its maximum (or zero) before buffering the body.
 */

import { STREAM_FRAME_HEADER_BYTES } from 'kappa-proto';

/** One message as a frame. */
export function frame(msg: Uint8Array): Uint8Array {
  if (msg.length === 0 || msg.length > 0xffff) throw new RangeError(`a frame holds 1..65535 bytes, not ${msg.length}`);
  const out = new Uint8Array(STREAM_FRAME_HEADER_BYTES + msg.length);
  out[0] = msg.length & 0xff;
  out[1] = msg.length >> 8;
  out.set(msg, STREAM_FRAME_HEADER_BYTES);
  return out;
}

/** Reassembles frames; after an error every later call fails the same way. */
export class FrameReader {
  private buf = new Uint8Array(0);
  private failed: string | null = null;

  constructor(private readonly max: number) {}

  /** Add a chunk; returns the whole frames it completed. Throws on a bad length prefix. */
  push(chunk: Uint8Array): Uint8Array[] {
    if (this.failed !== null) throw new RangeError(this.failed);
    const joined = new Uint8Array(this.buf.length + chunk.length);
    joined.set(this.buf, 0);
    joined.set(chunk, this.buf.length);
    const out: Uint8Array[] = [];
    let at = 0;
    while (joined.length - at >= STREAM_FRAME_HEADER_BYTES) {
      const len = (joined[at] ?? 0) | ((joined[at + 1] ?? 0) << 8);
      if (len === 0 || len > this.max) {
        this.failed = len === 0 ? 'empty frame' : `frame of ${len} bytes (max ${this.max})`;
        throw new RangeError(this.failed);
      }
      const end = at + STREAM_FRAME_HEADER_BYTES + len;
      if (end > joined.length) break;
      out.push(joined.slice(at + STREAM_FRAME_HEADER_BYTES, end));
      at = end;
    }
    this.buf = joined.slice(at);
    return out;
  }

  /** Bytes held for a frame not yet complete. */
  get buffered(): number {
    return this.buf.length;
  }
}
