//! Cameras (Mitsuba 3 sensors).
