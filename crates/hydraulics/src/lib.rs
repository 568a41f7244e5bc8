//! Hydraulic components of the electrohydraulic supply (dissertation eqs. 15-19, 22).
//!
//! This crate will own the gas-charged accumulator, the fixed-displacement pump, the
//! relief/bypass valve, the supply-line losses, on/off and throttle valves and the pump's
//! pressure switch. It holds no model yet: the work is tracked by the supply issue.
