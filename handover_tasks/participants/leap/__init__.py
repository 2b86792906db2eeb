"""Live hand tracking over the Leap Motion WebSocket protocol (v6 JSON frames).

The Leap Motion service (Orion V4) and, for Ultraleap's Gemini tracking,
the UltraleapTrackingWebSocket bridge serve JSON frames on
``ws://localhost:6437/v6.json``. ``client.LeapHandSource`` follows the first
tracked hand with the simulated one; ``calibration`` maps the tracker's frame
into the scene; ``playback`` serves recorded frames in the same protocol, for
tests and for trying a live session without a device.
"""
