"""Reads an rsx recording of examples/walker.rsx with the Python `mcap`
package (docs/viewer.md): the topics and schemas rsx documents, a summary
with statistics that match the messages, robot times that only move on."""
import json
import sys

from mcap.reader import make_reader

with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None, "no summary"
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert topics["/rsx/log"] == "foxglove.Log", topics
    assert topics["/rsx/arena"] == "foxglove.SceneUpdate", topics
    assert topics["/rsx/servo/1"] == "rsx.Servo", topics
    last = {}
    count = 0
    for schema, channel, message in reader.iter_messages(log_time_order=False):
        count += 1
        assert message.log_time >= last.get(channel.topic, 0), channel.topic
        last[channel.topic] = message.log_time
        if channel.message_encoding == "json":
            json.loads(message.data)
    assert count == summary.statistics.message_count, (count, summary.statistics.message_count)
    print(f"mcap (Python): {count} messages on {len(topics)} topics, up to {max(last.values()) / 1e9:.3f} s")
