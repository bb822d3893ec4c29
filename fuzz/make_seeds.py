#!/usr/bin/env python3
"""Writes the binary seed inputs of the fuzz targets into fuzz/seeds/.

The protobuf wire format is encoded by hand here (from the encoding
specification, not from our code) so the seeds are independent of the C++
encoder: Envelope / Batch / ModelUpdate (framework/proto/driftflow/
messages.proto) and WireHeader (wire.proto). Run from anywhere; the output
is deterministic, so re-running changes nothing.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def key(field, wire_type):
    return varint((field << 3) | wire_type)


def f_varint(field, n):
    return key(field, 0) + varint(n)


def f_bytes(field, data):
    return key(field, 2) + varint(len(data)) + data


def f_double(field, x):
    return key(field, 1) + struct.pack("<d", x)


def packed_doubles(field, xs):
    return f_bytes(field, b"".join(struct.pack("<d", x) for x in xs))


def batch(channels, rate, first, values, unit=b"m/s^2"):
    return (f_varint(1, channels) + f_double(2, rate) + f_varint(3, first) + f_varint(4, 0) +
            f_bytes(5, unit) + packed_doubles(6, values))


def model():
    return (packed_doubles(1, [0.0316]) + f_double(4, 1.2e-5) + f_double(5, 1e-7) +
            f_double(6, 1e-5) + f_double(7, -9.8) + f_double(8, -1234.5) +
            f_varint(10, 0) + f_varint(11, 12000))


def envelope(seq, body_field, body):
    return f_varint(1, seq) + f_bytes(body_field, body)


def header(kind, seq=0, samples=0, end=False, gap=False, major=1):
    h = (f_varint(1, major) + f_varint(2, 0) + f_bytes(3, b"raw") + f_bytes(4, b"host/capture/raw") +
         f_varint(5, seq) + f_varint(6, seq * 100) + f_bytes(7, b"steady") + f_varint(8, kind) +
         f_varint(9, 1) + f_varint(10, 0x1234567890))
    if samples:
        h += f_varint(11, samples)
    if end:
        h += f_varint(12, 1)
    if gap:
        h += f_varint(13, 1) + f_varint(14, 0)
    return h


def write(folder, name, data):
    path = os.path.join(HERE, "seeds", folder)
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, name), "wb") as f:
        f.write(data)


def main():
    write("envelope", "batch_1ch", envelope(0, 2, batch(1, 100.0, 0, [-9.81, -9.79, -9.80])))
    write("envelope", "batch_3ch", envelope(7, 2, batch(3, 100.0, 700, [0.1, 0.2, -9.8] * 4)))
    write("envelope", "batch_nan_inf",
          envelope(1, 2, batch(1, 100.0, 3, [float("nan"), float("inf"), -float("inf")])))
    write("envelope", "batch_channels0", envelope(2, 2, batch(0, 0.0, 0, [1.0, 2.0, 3.0])))
    write("envelope", "model", envelope(3, 3, model()))
    write("envelope", "end", envelope(9, 4, f_varint(1, 1200)))
    write("envelope", "no_sequence", f_bytes(2, batch(1, 100.0, 0, [1.0])))
    write("envelope", "empty", b"")
    write("wire_header", "hello", header(1))
    write("wire_header", "welcome", header(2))
    write("wire_header", "data", header(0, seq=5, samples=100))
    write("wire_header", "data_end", header(0, seq=6, end=True))
    write("wire_header", "data_gap", header(0, seq=9, samples=100, gap=True))
    write("wire_header", "refuse", header(3) + f_bytes(17, b"major versions differ"))
    write("wire_header", "resume", header(4) + f_varint(15, 1) + f_varint(16, 42))
    write("wire_header", "ack", header(5) + f_varint(16, 43))
    write("wire_header", "major2", header(1, major=2))
    # serial: byte 0 configuration, byte 1 chunking (tests/serial_source/fuzz_parsers.cpp)
    write("serial", "text_csv", bytes([0, 5]) + b"-0.012,0.034,-9.807\r\n0.1,0.2,-9.8\n1,2,3,4\n")
    write("serial", "text_header", bytes([0x20 | 8, 3]) + b"ax,ay,az\n1,2,3\n4,5,6\nbad\n")
    frame = b"\xaa\x55" + struct.pack("<h", -981) + b"\x00"
    write("serial", "binary_int16", bytes([1, 7]) + frame * 8)
    frame = b"\xaa" + struct.pack("<fi", -9.81, 12345)
    write("serial", "binary_f32_i32", bytes([1 | 2 | 4, 11]) + frame * 6)
    # plugin_params: byte 0 the plugin (of 13), then per parameter a choice
    # byte and 8 placing bytes (fuzz/fuzz_plugin_params.cpp): the defaults,
    # and the first parameters at their ends and in between.
    for i in range(13):
        write("plugin_params", "plugin_%d" % i, bytes([i]))
        write("plugin_params", "plugin_%d_ends" % i,
              bytes([i, 1, 2, 3, 4, 3, 0x80, 0, 0, 0, 0, 0, 0, 0]))


if __name__ == "__main__":
    main()
