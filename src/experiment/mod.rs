//! The experiment grid: the variants (`grid::variants`) and which of them a benchmark's grid
//! runs (`plan`), one run of a variant and seed trained and evaluated (`grid::run`, for either
//! task through `tasks::AnyRun`), what a run keeps (`records`: the driving run's record and the
//! rows that learn nothing, measured once), the folder that holds them (`folder`), and
//! Mini-RTS's scripted rows (`rts`), and DAgger with the experts' law (`dagger`, a diagnostic
//! on `i80-intent`). The tables and figures made from them are `report`'s.

pub mod dagger;
pub mod folder;
pub mod grid;
pub mod plan;
pub mod records;
pub mod rts;
pub mod tasks;
