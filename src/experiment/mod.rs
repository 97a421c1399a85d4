//! The experiment grid: which variants a benchmark's grid trains (`grid::variants`), one run of
//! a variant and seed trained and evaluated (`grid::run`, for either task through
//! `tasks::AnyRun`), what a run keeps (`records`: the driving run's record and the rows that
//! learn nothing, measured once), and Mini-RTS's scripted rows (`rts`). The tables and figures
//! made from them are `report`'s.

pub mod grid;
pub mod records;
pub mod rts;
pub mod tasks;
