// Newest-wins bookkeeping of the live session.
import test from 'node:test';
import assert from 'node:assert/strict';
import { Latest } from '../../src/serve/web/session.js';

test('answers are shown only when newer than the last shown', () => {
  const l = new Latest();
  const a = l.next(0);
  const b = l.next(1);
  const c = l.next(2);
  assert.deepEqual([a, b, c], [1, 2, 3]);
  assert.ok(l.busy);
  assert.equal(l.accept(b, 11), 10); // b arrives first: shown, round trip 10 ms
  assert.equal(l.accept(a, 12), null); // a is stale now: dropped
  assert.equal(l.accept(b, 13), null); // a duplicate: dropped
  assert.ok(l.busy);
  assert.equal(l.accept(c, 20), 18);
  assert.ok(!l.busy);
  assert.equal(l.accept(99, 30), null); // never sent
});

test('a skipped request never blocks newer answers', () => {
  const l = new Latest();
  const ids = [0, 1, 2, 3, 4].map((t) => l.next(t));
  // the server computed only the first and the last
  assert.notEqual(l.accept(ids[0], 5), null);
  assert.notEqual(l.accept(ids[4], 9), null);
  for (const id of ids.slice(1, 4)) assert.equal(l.accept(id, 10), null);
  assert.equal(l.sentAt.size, 0);
});
