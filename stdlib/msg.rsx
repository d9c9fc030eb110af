# msg — messages between robots through the hub (`rsx hub`, the hub a
# scenario runs, or an MQTT broker: `mqtt://HOST/PREFIX`). A robot connects
# with `winsock(addr)` (or `--hub ADDR`; its name is `--robot NAME`). A message is a map
#   {from: "A2", to: "A1" or nil, kind: "tick", data: ..., time: ms}
# where `time` is the sender's robot time.
#
# Native functions (always available as msg.NAME):
#   send(to, kind, data)      one robot
#   broadcast(kind, data)     every other robot
#   recv(ms)                  the next message within ms of robot time, or nil
#   expect(from, kind, ms)    the next `kind` from `from`. The seed paper's rule:
#                             if it does not come within the calculated time ms,
#                             broadcast `warning` and wait ms once more; if again
#                             nothing comes, broadcast `task_failure` and `halt`:
#                             every robot stops, exit code 3
#   offer(tasks)              announce the tasks `start()` may ask of this robot:
#                             {option: [valid selections] or nil for any}
#   next_task(ms)             wait for a `start()` addressed to this robot:
#                             {id, type, robot, by}, or nil
#   task_start(id, type)      broadcast the events of the paper ...
#   task_complete(id, type)   ... (`synchronize(robot, ms)` waits for this one)
#   task_failure(id, err)     ... and this one when a task failed, with why (err)
#   position(landmark)        broadcast a position report (with x, y for a mobile
#                             robot, servo positions for an arm)
#   name()                    this robot's name
#   connected()               whether the hub connection is up (a lost
#                             connection comes back by itself)
#   last_error()              why winsock() failed, or the last thing that went
#                             wrong on the connection (lost, not delivered); nil
#   stats()                   what the messaging counted: {sent, received,
#                             dropped, dropped_kinds, oversized, duplicates,
#                             reconnects, pending}
#
# send() to a robot that is neither connected nor expected by the hub (a
# scenario's robots, `rsx hub --robots`, `?robots=` of a broker) is an error;
# a message to an expected robot waits for it (30 s by default).
#
# Messages that arrive while a robot waits for another stay queued for the
# next recv/expect; a `halt` from any robot stops this one at once. A robot
# that does not take its messages keeps the newest: past 8 MiB (or 10 000
# messages) the oldest are dropped unread, counted in stats().
# A lost connection comes back by itself: a wait goes on meanwhile (and is
# `No connection` only if its time is up with the link still down); a send
# waits up to 5 s for the link.

# Waits for the next message of one kind (from anyone), or nil after ms.
func recv_kind(kind, ms)
  let until = time() + ms
  let left = ms
  while left >= 0 do
    let m = recv(left)
    if m == nil then return nil end
    if m.kind == kind then return m end
    left = until - time()
  end
  return nil
end
