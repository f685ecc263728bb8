// Decoding spherelet.v1.Patch messages (proto/spherelet/v1/patch.proto) from /v1/patch/{name}
// bodies and /v1/region streams (each Patch preceded by its size as a base-128 varint), with
// protobufjs' wire reader. Malformed bytes raise an Error saying what and where; nothing is
// returned half-decoded.
//
// A decoded Patch: { id (BigInt, TriangleId::raw()), name (the id's text, made here: servers
//   since 2026-12-21 no longer send it), firstLevel, lastLevel,
//   coefficientCount, quantum, bound (decoded from `bound_code`, or an old server's double),
//   coefficients (Uint8Array), childBounds (Uint8Array of bound codes, one per child),
//   mask (Uint8Array: a deep patch's subdivision, empty for the others) }.

import protobuf from 'protobufjs/minimal.js';

import { triangleLevel, triangleName } from './triangle-name.js';

const { Reader } = protobuf;

// Wire types of proto3 (the encoding guide): varint, 64-bit, length-delimited, 32-bit.
const VARINT = 0;
const FIXED64 = 1;
const LENGTH = 2;
const FIXED32 = 5;

// A bound code (patch.proto, `bound_code`): 0 is exactly 0, 1..254 are 2^((c - 128) / 8), 255 is
// unbounded. Codes round up, so the value is never below the server's bound.
export function boundFromCode(code) {
  if (code === 0) return 0;
  if (code >= 255) return Infinity;
  return 2 ** ((code - 128) / 8);
}

function expect(field, wire, want) {
  if (wire !== want) throw new Error(`patch field ${field} has wire type ${wire}, not ${want}`);
}

function decodeFields(reader, end) {
  const p = {
    id: 0n,
    name: '',
    firstLevel: 0,
    lastLevel: 0,
    coefficientCount: 0,
    quantum: 0,
    bound: 0,
    coefficients: new Uint8Array(0),
    childBounds: new Uint8Array(0),
    mask: new Uint8Array(0),
  };
  while (reader.pos < end) {
    const tag = reader.uint32();
    const field = tag >>> 3;
    const wire = tag & 7;
    switch (field) {
      case 1: {
        // fixed64: read as two 32-bit halves, since a Number cannot hold 64 bits.
        expect(field, wire, FIXED64);
        const low = reader.fixed32();
        const high = reader.fixed32();
        p.id = (BigInt(high) << 32n) | BigInt(low);
        break;
      }
      case 2:
        expect(field, wire, LENGTH);
        p.name = reader.string();
        break;
      case 3:
        expect(field, wire, VARINT);
        p.firstLevel = reader.int32();
        break;
      case 4:
        expect(field, wire, VARINT);
        p.lastLevel = reader.int32();
        break;
      case 5:
        expect(field, wire, VARINT);
        p.coefficientCount = reader.uint32();
        break;
      case 6:
        expect(field, wire, FIXED64);
        p.quantum = reader.double();
        break;
      case 7:  // `bound` as a double: servers before 2026-12-21
        expect(field, wire, FIXED64);
        p.bound = reader.double();
        break;
      case 12:
        expect(field, wire, VARINT);
        p.bound = boundFromCode(reader.uint32());
        break;
      case 8:
        expect(field, wire, LENGTH);
        p.coefficients = reader.bytes();
        break;
      case 11:
        expect(field, wire, LENGTH);
        p.childBounds = reader.bytes();  // `children`: one bound code per child
        break;
      case 10:
        expect(field, wire, LENGTH);
        p.mask = reader.bytes();
        break;
      default:
        if (field === 0) throw new Error('patch has a field numbered 0');
        reader.skipType(wire);  // a newer server's field: ignored (patch.proto's rules)
    }
  }
  if (reader.pos !== end) throw new Error('patch ends inside a field');
  if (!p.name && triangleLevel(p.id) >= 0) p.name = triangleName(p.id);
  return p;
}

function asBytes(bytes) {
  if (bytes instanceof Uint8Array) return bytes;
  if (bytes instanceof ArrayBuffer) return new Uint8Array(bytes);
  if (ArrayBuffer.isView(bytes)) return new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  throw new TypeError('patch bytes must be an ArrayBuffer or a typed array');
}

// Protobufjs throws RangeError("index out of range ...") on truncation: one clear Error instead.
function withContext(what, f) {
  try {
    return f();
  } catch (e) {
    throw new Error(`${what}: ${e instanceof RangeError ? 'truncated' : e.message}`);
  }
}

// One /v1/patch/{name} body.
export function decodePatch(bytes) {
  const b = asBytes(bytes);
  return withContext('patch', () => decodeFields(Reader.create(b), b.length));
}

// A whole /v1/region body -> array of Patch objects, in stream order.
export function decodePatchStream(bytes) {
  const decoder = new PatchStreamDecoder();
  const patches = decoder.push(bytes);
  decoder.end();
  return patches;
}

// The incremental form, for a streaming fetch: push() each chunk as it arrives and get the
// patches it completes; end() once the body is over (an Error if it stopped inside a patch).
export class PatchStreamDecoder {
  constructor() {
    this.pending = new Uint8Array(0);
    this.count = 0;
  }

  push(chunk) {
    const c = asBytes(chunk);
    let buf = c;
    if (this.pending.length > 0) {
      buf = new Uint8Array(this.pending.length + c.length);
      buf.set(this.pending);
      buf.set(c, this.pending.length);
    }
    const out = [];
    let pos = 0;
    while (pos < buf.length) {
      const frame = readLength(buf, pos);
      if (frame === null) break;  // the length itself is still incomplete
      const start = pos + frame.bytes;
      if (start + frame.length > buf.length) break;  // the patch is still incomplete
      const index = this.count;
      out.push(
        withContext(`region patch ${index}`, () => {
          const reader = Reader.create(buf.subarray(start, start + frame.length));
          return decodeFields(reader, frame.length);
        }),
      );
      this.count += 1;
      pos = start + frame.length;
    }
    this.pending = buf.slice(pos);
    return out;
  }

  end() {
    if (this.pending.length > 0) {
      throw new Error(
        `region stream truncated: ${this.pending.length} bytes after patch ${this.count - 1}`,
      );
    }
  }
}

// A base-128 varint length at pos: { length, bytes } or null when the buffer ends inside it.
function readLength(buf, pos) {
  let value = 0;
  for (let i = 0; i < 5; i++) {
    if (pos + i >= buf.length) return null;
    const b = buf[pos + i];
    value += (b & 0x7f) * 2 ** (7 * i);
    if ((b & 0x80) === 0) {
      if (value > 0x7fffffff) throw new Error('region stream: a patch length over 2 GiB');
      return { length: value, bytes: i + 1 };
    }
  }
  throw new Error('region stream: a patch length longer than 5 bytes');
}
