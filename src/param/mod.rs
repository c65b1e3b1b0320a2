//! Disk and sphere parameterizations (thesis §2.1, §2.2).
