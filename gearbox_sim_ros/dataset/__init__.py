"""Bags and sweeps as labelled arrays (xarray, backed by lazy dask arrays).

>>> from gearbox_sim_ros.dataset import open_bag, open_sweep
>>> ds = open_bag("dataset/003_crack_angle_deg-90")
>>> ds.accel.sel(channel="sensor1_x")            # (time,), m/s^2, lazy
>>> ds.fault_type, ds.pinion_angle               # per-sample label and shaft angle
>>> sweep = open_sweep("dataset")                # dims (case, channel, time)

:func:`open_bag` gives, along ``time`` (s since sample 0):

* ``accel`` (channel x time, m/s^2), ``mesh_force`` (N), ``mesh_stiffness``
  (N/m), ``transmission_error`` (m), ``tacho`` (once-per-revolution pulse);
* coordinates ``time``, ``sample_index`` and ``pinion_angle`` (rad, from the
  tacho topic);
* per-sample labels, from each chunk's ``fault_id`` looked up in the
  fault-state topic: ``fault_id``, ``fault_type`` (0 healthy, 1 spall, 2
  crack, 3 both; CF ``flag_values``/``flag_meanings``), the fault's sizes in
  SI (``spall_length``, ``spall_width``, ``spall_depth``, ``crack_angle``) and
  the operating point (``pinion_speed`` rad/s, ``load_torque`` N m);
* the fault states themselves along ``fault_state``;
* the configuration (``config_yaml``), ``seed`` and the bag's other recorded
  facts as attributes.

Reading is lazy: opening a bag reads it once, message by message, to index
its chunks (memory grows with the number of chunks, not samples); the
samples are read per block of ``block_seconds`` when computed, straight from
the MCAP chunks that hold them (the files' chunk indexes give the offsets).
A bag whose chunk labels do not match its fault-state topic is an error.
"""

from ._bag import FAULT_TYPES, BagIndex, index_bag, open_bag
from ._sweep import open_sweep

__all__ = ["FAULT_TYPES", "BagIndex", "index_bag", "open_bag", "open_sweep"]
