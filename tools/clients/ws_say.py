#!/usr/bin/env python3
"""Says a line on a toonface Animator over WebSocket and prints what comes
back until the face has said it:
python3 ws_say.py ws://127.0.0.1:8080/ws "Hello there." [SECRET]"""
import asyncio, sys
import websockets

async def main(url, text, secret=None):
    async with websockets.connect(url) as ws:
        if secret:
            await ws.send(f"! auth {secret}")
        await ws.send(f'! notify on\n$ "{text}"')
        async for line in ws:
            print(line)
            if line.startswith("SPEECH end"):
                break

asyncio.run(main(*sys.argv[1:]))
