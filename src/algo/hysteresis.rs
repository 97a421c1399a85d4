//! The selector's deployment rule: a new label is adopted once it has been the argmax for a
//! number of consecutive steps, so that a flickering argmax does not flip the generator's skill.

/// Deployment rule of the selector: a new label is adopted once it has been the argmax for
/// `steps` consecutive steps; the first step adopts the argmax at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hysteresis {
    steps: usize,
    current: Option<usize>,
    candidate: usize,
    count: usize,
}

impl Hysteresis {
    /// A rule with `steps` >= 1.
    pub fn new(steps: usize) -> Self {
        Hysteresis {
            steps: steps.max(1),
            current: None,
            candidate: 0,
            count: 0,
        }
    }

    /// Consecutive steps a new argmax needs before it is adopted.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Forget the current label (a new episode).
    pub fn reset(&mut self) {
        self.current = None;
        self.count = 0;
    }

    /// The label to use given this step's argmax.
    pub fn update(&mut self, argmax: usize) -> usize {
        match self.current {
            None => {
                self.current = Some(argmax);
                self.count = 0;
            }
            Some(c) if c == argmax => self.count = 0,
            Some(_) => {
                if self.count > 0 && self.candidate == argmax {
                    self.count += 1;
                } else {
                    self.candidate = argmax;
                    self.count = 1;
                }
                if self.count >= self.steps {
                    self.current = Some(argmax);
                    self.count = 0;
                }
            }
        }
        self.current.expect("set above")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hysteresis_holds_a_label_against_short_flicker() {
        let mut h = Hysteresis::new(3);
        let seq = [1, 0, 1, 0, 0, 0, 0, 2, 2, 1, 2, 2, 2];
        let got: Vec<usize> = seq.iter().map(|&a| h.update(a)).collect();
        assert_eq!(got, vec![1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 2]);
        h.reset();
        assert_eq!(h.update(2), 2);
        let mut plain = Hysteresis::new(1);
        assert_eq!(
            seq.iter().map(|&a| plain.update(a)).collect::<Vec<_>>(),
            seq.to_vec()
        );
    }
}
