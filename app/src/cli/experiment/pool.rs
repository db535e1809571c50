//! Runs of the grid, `jobs` at a time, each on a thread of its own; the
//! caller hears each end in order of ending. A failed run stops the others
//! after their current one.

use std::collections::VecDeque;
use std::sync::Mutex;
use std::sync::mpsc;

use anyhow::Result;

/// Runs `work` on every item of `todo`, `jobs` at once, handing each item
/// and its result to `done` as it ends; returns the first error, of a run
/// (`name` says which) or of `done`.
pub fn run_all<T: Send, R: Send>(
    todo: VecDeque<T>,
    jobs: usize,
    work: impl Fn(&T) -> Result<R> + Sync,
    name: impl Fn(&T) -> String,
    mut done: impl FnMut(R) -> Result<()>,
) -> Result<()> {
    let queue = Mutex::new(todo);
    let (send, receive) = mpsc::channel();
    std::thread::scope(|scope| -> Result<()> {
        for _ in 0..jobs {
            let send = send.clone();
            let (queue, work) = (&queue, &work);
            scope.spawn(move || {
                loop {
                    // Popped apart: a guard in a `while let` would hold the
                    // queue for the whole run, one run at a time.
                    let next = queue.lock().expect("queue lock").pop_front();
                    let Some(item) = next else { break };
                    let result = work(&item);
                    let failed = result.is_err();
                    if send.send((item, result)).is_err() || failed {
                        break;
                    }
                }
            });
        }
        drop(send);
        for (item, result) in receive {
            match result {
                Ok(result) => done(result)?,
                Err(e) => {
                    queue.lock().expect("queue lock").clear();
                    return Err(e.context(format!("run {}", name(&item))));
                }
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Barrier};

    #[test]
    fn jobs_run_at_once() {
        // Each run waits for the other to start: one at a time would hang,
        // so the barrier's wait is bounded by a second thread's timeout.
        let barrier = Arc::new(Barrier::new(2));
        let (tx, rx) = mpsc::channel();
        let b = barrier.clone();
        std::thread::spawn(move || {
            let result = run_all(
                VecDeque::from([1, 2]),
                2,
                |&n| {
                    b.wait();
                    Ok(n * 10)
                },
                |n| n.to_string(),
                |_| Ok(()),
            );
            let _ = tx.send(result.is_ok());
        });
        let finished = rx.recv_timeout(std::time::Duration::from_secs(30));
        assert_eq!(finished, Ok(true), "two jobs did not run at once");
    }

    #[test]
    fn every_item_is_done_once_and_a_failure_names_its_run() {
        let mut seen = Vec::new();
        run_all(
            (0..10).collect(),
            3,
            |&n| Ok(n),
            |n| n.to_string(),
            |n| {
                seen.push(n);
                Ok(())
            },
        )
        .unwrap();
        seen.sort();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
        let e = run_all(
            (0..4).collect(),
            1,
            |&n| {
                if n == 2 {
                    anyhow::bail!("broke")
                } else {
                    Ok(n)
                }
            },
            |n| format!("r{n}"),
            |_| Ok(()),
        )
        .unwrap_err();
        assert_eq!(format!("{e:#}"), "run r2: broke");
    }
}
