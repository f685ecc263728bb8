// Triangle names (docs/design.md, "Triangle names"; core/include/spherelet/core/
// triangle_id.h): "07-0312" <-> the 64-bit id as a BigInt. Root in the top 5 bits, 2 bits per
// level, then a sentinel 1 bit. Parsing is as strict as the server's: anything else is an Error.

const MAX_LEVEL = 29;
const MAX_ROOTS = 20;

export function triangleIdFromName(name) {
  const m = /^([0-9]{2})(?:-([0-3]{1,29}))?$/.exec(name);
  if (!m) throw new Error(`not a triangle name: '${String(name).slice(0, 40)}'`);
  const root = Number(m[1]);
  if (root >= MAX_ROOTS) throw new Error(`not a triangle name: root ${root} >= ${MAX_ROOTS}`);
  const path = m[2] ?? '';
  let raw = BigInt(root) << 59n;
  for (let k = 1; k <= path.length; k++) raw |= BigInt(Number(path[k - 1])) << BigInt(59 - 2 * k);
  return raw | (1n << BigInt(58 - 2 * path.length));
}

export function triangleLevel(id) {
  for (let level = MAX_LEVEL; level >= 0; level--) {
    if ((id >> BigInt(58 - 2 * level)) & 1n) return level;
  }
  return -1;
}

export function triangleName(id) {
  const level = triangleLevel(id);
  if (level < 0) throw new Error('not a triangle id');
  let s = String(Number(id >> 59n)).padStart(2, '0');
  if (level > 0) s += '-';
  for (let k = 1; k <= level; k++) s += String(Number((id >> BigInt(59 - 2 * k)) & 3n));
  return s;
}
