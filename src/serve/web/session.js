// The page's side of the live session: numbered requests over one WebSocket, and the rule that
// the newest plan wins. Every request gets an id; a plan answer is shown only when its id is
// newer than the last plan answer shown, so an answer that arrives after a newer one (or for a
// request the server skipped) is dropped. `Latest` is pure and unit-tested
// (tests/js/session.test.mjs); `Session` wraps a WebSocket with it.

/** Newest-wins bookkeeping of numbered requests. */
export class Latest {
  constructor() {
    this.nextId = 1;
    this.shown = 0;
    this.sentAt = new Map();
  }

  /** A new request id, stamped with the time it was sent. */
  next(now) {
    const id = this.nextId++;
    this.sentAt.set(id, now);
    return id;
  }

  /** The newest id handed out (0 before any). */
  get newest() {
    return this.nextId - 1;
  }

  /**
   * Whether an answer with this id is to be shown; returns the round trip in milliseconds, or
   * null for a stale answer. Ids older than the shown one are forgotten.
   */
  accept(id, now) {
    if (!(id > this.shown) || !this.sentAt.has(id)) return null;
    this.shown = id;
    const rtt = now - this.sentAt.get(id);
    for (const k of this.sentAt.keys()) if (k <= id) this.sentAt.delete(k);
    return rtt;
  }

  /** True while a request newer than the shown answer is in flight. */
  get busy() {
    return this.newest > this.shown;
  }
}

/** A WebSocket session to the server: plan answers through `Latest`, other ops in order. */
export class Session {
  constructor(url, { onPlan, onOther, onState }) {
    this.url = url;
    this.latest = new Latest();
    this.otherWaiters = new Map();
    this.onPlan = onPlan;
    this.onOther = onOther;
    this.onState = onState;
    this.queue = [];
    this.connect();
  }

  connect() {
    this.ws = new WebSocket(this.url);
    this.ws.onopen = () => {
      this.onState?.('open');
      for (const m of this.queue.splice(0)) this.ws.send(m);
    };
    this.ws.onclose = () => {
      this.onState?.('closed');
    };
    this.ws.onmessage = (ev) => {
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch {
        return;
      }
      if (msg.op === 'plan') {
        const rtt = this.latest.accept(msg.id, performance.now());
        if (rtt !== null) this.onPlan(msg, rtt);
      } else {
        const waiter = this.otherWaiters.get(msg.id);
        if (waiter) {
          this.otherWaiters.delete(msg.id);
          waiter(msg);
        } else if (msg.op === 'error' && msg.id !== null && msg.id > this.latest.shown) {
          // a plan request the server could not decode: newest-wins still applies
          const rtt = this.latest.accept(msg.id, performance.now());
          if (rtt !== null) this.onPlan({ ...msg, op: 'plan' }, rtt);
        } else {
          this.onOther?.(msg);
        }
      }
    };
  }

  send(obj) {
    const text = JSON.stringify(obj);
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(text);
    else this.queue.push(text);
  }

  /** Sends a plan request; returns its id. */
  plan(payload) {
    const id = this.latest.next(performance.now());
    this.send({ op: 'plan', id, ...payload });
    return id;
  }

  /** Sends another request; resolves with its answer. */
  request(op, payload) {
    const id = this.latest.next(performance.now());
    this.latest.sentAt.delete(id); // not a plan: newest-wins does not apply
    return new Promise((resolve) => {
      this.otherWaiters.set(id, resolve);
      this.send({ op, id, ...payload });
    });
  }
}
