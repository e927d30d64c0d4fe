#!/usr/bin/env python3
"""Streams a 16-bit WAV to a toonface Animator in 20 ms chunks, as a TTS
would: python3 stream_wav.py HOST PORT FILE.wav"""
import base64, socket, sys, time, wave

host, port, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
w = wave.open(path)
assert w.getsampwidth() == 2, "16-bit PCM"
rate, per = w.getframerate(), w.getframerate() // 50  # frames in 20 ms
s = socket.create_connection((host, port))
s.sendall(b"! notify on\r\n&< %d %d s16\r\n" % (rate, w.getnchannels()))
start = time.monotonic()
for k in range(0, w.getnframes(), per):
    s.sendall(b"&= " + base64.b64encode(w.readframes(per)) + b"\r\n")
    time.sleep(max(0.0, start + (k + per) / rate - time.monotonic()))
s.sendall(b"&.\r\n")
for line in s.makefile():
    print(line.rstrip())
    if line.startswith("SPEECH end"):
        break
