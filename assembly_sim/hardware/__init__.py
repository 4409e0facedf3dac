"""The Segbot fleet (engine ``"segbot"``): serial packets out, mocap frames in.

* :mod:`.packets`: the 5-byte command packet of Appendix A.2.1, encode / decode.
* :mod:`.firmware`: the robot firmware's parser and motion loop (Appendix A.2.3), emulated.
* :mod:`.mocap`: NatNet / relay mocap frames (Appendix A.2.2), parse, encode, UDP.
* :mod:`.plant`: ``SegbotPlant``, the Plant protocol on links + mocap + a clock.
* :mod:`.emulator`: the emulated fleet, so the hardware path runs without hardware.
* :mod:`.calibrate`: the MATLAB's calibrate mode (ten +-1 ft moves, median ratio -> eps).
* :mod:`.script`: manual-mode command scripts (``turn 90deg``, ``drive 0.3``).
* :mod:`.runlog`: ``log.jsonl``, every packet sent and frame received.
* :mod:`.pty`: emulated radios on pseudo-terminals (``hw emulate``).
* :mod:`.command`: ``assembly-sim hw run|calibrate|manual|emulate``.

Importing this package needs only numpy and the standard library; pyserial is imported
when a serial link is opened (:func:`.links.open_link`).
"""

from .clock import ManualClock, WallClock
from .emulator import EmulatedFleet
from .firmware import FirmwareParams, PacketParser, SegbotFirmware, motion_time
from .links import MemoryLink, open_link
from .mocap import MemoryMocap, MocapFrame, UdpMocapReceiver, UdpMocapSender
from .packets import Packet, PacketError, WheelGeometry, decode, encode
from .plant import FixedWait, HardwareError, SegbotPlant, WaitModel
from .runlog import RunLog

__all__ = [
    "EmulatedFleet", "FirmwareParams", "FixedWait", "HardwareError", "ManualClock",
    "MemoryLink", "MemoryMocap", "MocapFrame", "Packet", "PacketError", "PacketParser",
    "RunLog", "SegbotFirmware", "SegbotPlant", "UdpMocapReceiver", "UdpMocapSender",
    "WaitModel", "WallClock", "WheelGeometry", "decode", "encode", "motion_time", "open_link",
]
