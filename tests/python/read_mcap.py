"""Decode every message of a slosh-ecs MCAP file with the official Python readers, from the
schemas embedded in the file (protobuf descriptors, JSON schemas): an implementation this
project does not write. Prints one JSON line of counts; exits non-zero on any failure."""

import json
import sys

from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


class JsonDecoderFactory(McapDecoderFactory):
    """JSON messages with a jsonschema schema: decoded with the standard library."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding == "json" and schema is not None and schema.encoding == "jsonschema":
            json.loads(schema.data)  # the embedded schema must itself be valid JSON
            return lambda data: json.loads(data)
        return None


path = sys.argv[1]
counts = {}
points = None
fields = None
last = {}
with open(path, "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
    summary = reader.get_summary()
    assert summary is not None, "no summary section"
    for schema, channel, message, decoded in reader.iter_decoded_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        assert message.log_time >= last.get(channel.topic, 0), "log time goes back"
        last[channel.topic] = message.log_time
        if channel.topic == "/particles":
            assert schema.name == "foxglove.PointCloud"
            assert decoded.frame_id == "tank"
            fields = [(fl.name, fl.offset, fl.type) for fl in decoded.fields]
            points = len(decoded.data) // decoded.point_stride
        elif channel.topic == "/tf":
            assert schema.name == "foxglove.FrameTransform"
            assert decoded.parent_frame_id == "world" and decoded.child_frame_id == "tank"
        elif channel.topic == "/tank/walls":
            assert schema.name == "foxglove.SceneUpdate"
            assert decoded.entities[0].frame_locked
        elif channel.topic.startswith("/probes/"):
            assert channel.message_encoding == "json"
            assert isinstance(decoded["elevation"], float)
        elif channel.topic == "/stats":
            assert decoded["particles"] > 0
    metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}

assert "scene" in metadata["run"], metadata.keys()
print(json.dumps({"counts": counts, "points": points, "fields": fields}))
