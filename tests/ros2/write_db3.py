#!/usr/bin/env python3
"""A rosbag2 sqlite3 writer independent of ours (Python's standard sqlite3 module, rosbag2_storage_default_plugins'
schema) for the replay tests: `write_db3.py IN.json OUT.db3 [--folder DIR]`, IN a JSON list of
{topic, type, log_time, cdr_hex} (log_time in nanoseconds, a number or a decimal string). With --folder, OUT.db3
is written inside DIR with the metadata.yaml that `ros2 bag record` writes beside it."""
import json
import os
import sqlite3
import sys

SCHEMA = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL,
                    type_description_hash TEXT NOT NULL);
CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, encoding TEXT NOT NULL,
                                 encoded_message_definition TEXT NOT NULL, type_description_hash TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
                      data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
"""


def main(argv):
    if len(argv) not in (3, 5) or (len(argv) == 5 and argv[3] != "--folder"):
        print(__doc__, file=sys.stderr)
        return 2
    messages = json.load(open(argv[1]))
    out = argv[2]
    if len(argv) == 5:
        os.makedirs(argv[4], exist_ok=True)
        out = os.path.join(argv[4], os.path.basename(argv[2]))
    if os.path.exists(out):
        os.remove(out)
    db = sqlite3.connect(out)
    db.executescript(SCHEMA)
    db.execute("INSERT INTO schema VALUES (4, 'jazzy')")
    topics = {}
    for m in messages:
        if m["topic"] not in topics:
            topics[m["topic"]] = len(topics) + 1
            db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '', '')", (topics[m["topic"]], m["topic"], m["type"]))
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (topics[m["topic"]], int(m["log_time"]), bytes.fromhex(m["cdr_hex"])))
    db.commit()
    db.close()
    if len(argv) == 5:
        times = [int(m["log_time"]) for m in messages] or [0]
        with open(os.path.join(argv[4], "metadata.yaml"), "w") as f:
            f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                    f"  duration:\n    nanoseconds: {max(times) - min(times)}\n"
                    f"  starting_time:\n    nanoseconds_since_epoch: {min(times)}\n"
                    f"  message_count: {len(messages)}\n  relative_file_paths:\n    - {os.path.basename(out)}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
