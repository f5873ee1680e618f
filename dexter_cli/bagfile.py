"""rosbag2-compatible MCAP files: writing a capture, reading messages back.

The file follows the MCAP ``ros2`` profile as rosbag2's MCAP storage plugin
writes it (the Jazzy default storage): one schema per message type with the
full ``ros2msg`` definition, one channel per topic with ``cdr`` encoding and
the ``offered_qos_profiles`` and ``topic_type_hash`` metadata, log time = the
receive time and publish time = the source time (ns since the epoch), chunks
compressed with zstd. ``ros2 bag info``/``play``, Foxglove and PlotJuggler
read such a file without a metadata.yaml next to it.
"""

from .msgdefs import DefinitionNotFound, full_text

PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"


def write_mcap(path, channels, messages, library="dexter record"):
    """Write a capture to ``path``.

    Parameters
    ----------
    channels : dict
        topic -> :class:`dexter_cli.capture.Channel`.
    messages : list of dexter_cli.capture.Message
        Written in receive-time order; messages of topics without a definition are left out.

    Returns
    -------
    dict
        topic -> number of messages written.
    """
    from mcap.writer import Writer

    counts = {}
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile=PROFILE, library=library)
        schema_ids, channel_ids = {}, {}
        for topic, channel in sorted(channels.items()):
            if channel.type_name not in schema_ids:
                try:
                    text = full_text(channel.type_name)
                except DefinitionNotFound:
                    continue
                schema_ids[channel.type_name] = writer.register_schema(channel.type_name, SCHEMA_ENCODING,
                                                                       text.encode())
            channel_ids[topic] = writer.register_channel(
                topic, MESSAGE_ENCODING, schema_ids[channel.type_name],
                {"offered_qos_profiles": channel.offered_qos, "topic_type_hash": channel.type_hash})
            counts[topic] = 0
        for message in sorted(messages, key=lambda m: m.log_time_ns):
            channel_id = channel_ids.get(message.topic)
            if channel_id is None:
                continue
            writer.add_message(channel_id, log_time=message.log_time_ns, data=message.data,
                               publish_time=message.publish_time_ns, sequence=counts[message.topic])
            counts[message.topic] += 1
        writer.finish()
    return counts


def read_mcap(path, topics=None):
    """Messages of an MCAP file as (topic, type name, CDR bytes, log time ns), in log-time order."""
    from mcap.reader import make_reader

    with open(path, "rb") as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages(topics=topics, log_time_order=True):
            yield channel.topic, schema.name if schema is not None else "", message.data, message.log_time


def decode(type_name, data):
    """A ROS message object from CDR bytes (rclpy's deserializer and the installed type)."""
    from rclpy.serialization import deserialize_message

    from .capture import message_class

    return deserialize_message(data, message_class(type_name))
