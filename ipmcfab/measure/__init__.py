"""Measurements from the lab: video tracking of the robot, speed from tracked positions."""
