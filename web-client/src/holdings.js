// What the worker holds, by the requests it came from, so that nothing held is asked for again
// and detail that has left the view can be freed (issue 5).
//
// A record is one /v1/region answer: its box, its max_error (once complete) and the ids of the
// patches it brought or found already held. The server's rule (docs/http.md, "have=E0") is about
// the same box: the E stream holds every patch of the E0 stream. A record for a box that contains
// the asked one serves as its basis too, since a smaller box needs a subset of the patches; this is
// why records whose box contains another's are never freed before it (freeing goes by "does the
// box meet the view", which a containing box does whenever the contained one does).

import { boxContains, boxIntersects } from './geo.js';

export class Holdings {
  constructor() {
    this.records = [];
    this.refs = new Map(); // patch id (string) -> number of records listing it
  }

  get patchCount() {
    return this.refs.size;
  }

  holds(id) {
    return this.refs.has(id);
  }

  // The complete record to ask with have=: its box contains `box`, its max_error is the least.
  basisFor(box) {
    let best = null;
    for (const r of this.records) {
      if (r.complete && boxContains(r.box, box) && (!best || r.maxError < best.maxError)) best = r;
    }
    return best;
  }

  begin(box, maxError, { pinned = false } = {}) {
    const record = { box, maxError, complete: false, pinned, ids: new Set() };
    this.records.push(record);
    return record;
  }

  // Lists the patch in the record; true when nothing held it before (the caller applies it).
  add(record, id) {
    if (record.ids.has(id)) return false;
    record.ids.add(id);
    const n = this.refs.get(id) ?? 0;
    this.refs.set(id, n + 1);
    return n === 0;
  }

  // The stream ended with its final chunk: the record now holds its box at its max_error. Records
  // it supersedes (box inside, max_error no smaller) are folded into it.
  complete(record) {
    record.complete = true;
    for (const r of this.records) {
      if (r === record || !r.complete || r.pinned) continue;
      if (boxContains(record.box, r.box) && r.maxError >= record.maxError) {
        for (const id of r.ids) this.add(record, id);
        this.drop(r);
      }
    }
    this.records = this.records.filter((r) => !r.dropped);
  }

  // Frees every record whose box misses `view` (pinned ones stay); returns the ids no record
  // lists any more, for the core to remove.
  release(view) {
    const freed = [];
    for (const r of this.records) {
      if (!r.pinned && !boxIntersects(r.box, view)) freed.push(...this.drop(r));
    }
    this.records = this.records.filter((r) => !r.dropped);
    return freed;
  }

  // An incomplete record (aborted stream) can be no basis; its patches stay listed until freed.
  drop(record) {
    record.dropped = true;
    const freed = [];
    for (const id of record.ids) {
      const n = this.refs.get(id) - 1;
      if (n === 0) {
        this.refs.delete(id);
        freed.push(id);
      } else {
        this.refs.set(id, n);
      }
    }
    record.ids.clear();
    return freed;
  }
}
