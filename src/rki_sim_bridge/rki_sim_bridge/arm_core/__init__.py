"""ROS-free simulation core of the manipulator (Lecture 3.1 sensors, 3.3 dynamics, 3.4 drives).

Modules:
    arm_sim: fixed-step simulation of H(q) q'' = tau - h(q, q') with motor
        drives (PI current loop, torque constant, gear), friction, torque
        limits, model mismatch and joint sensors (encoder, tachometer).
    png: a tiny PNG line-plot writer (no matplotlib).
"""

from rki_sim_bridge.arm_core.arm_sim import ArmSim, ArmSimConfig, CommandMode, SensorReading, StepResult

__all__ = ['ArmSim', 'ArmSimConfig', 'CommandMode', 'SensorReading', 'StepResult']
