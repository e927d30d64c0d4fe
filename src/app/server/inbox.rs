//! The main loop's side of the clients: each one's queue of records,
//! taken within budgets, round robin.

use std::sync::mpsc::{Receiver, TryRecvError};

use super::{CLIENT_BUDGET, LOOP_BUDGET};
use crate::stage::Input;

/// The main loop's side of the clients: each one's queue of records, taken
/// within budgets.
#[derive(Debug)]
pub struct Inbox {
    joined: Receiver<Receiver<Input>>,
    queues: Vec<Receiver<Input>>,
    /// Whose turn it is to go first.
    next: usize,
}

impl Inbox {
    pub(super) fn new(joined: Receiver<Receiver<Input>>) -> Inbox {
        Inbox {
            joined,
            queues: Vec::new(),
            next: 0,
        }
    }

    /// Appends this loop's share of what the clients sent to `out`: one
    /// input from each client in turn (starting one further each loop),
    /// until each has spent [`CLIENT_BUDGET`], all together
    /// [`LOOP_BUDGET`], or nothing is waiting.
    pub fn take(&mut self, out: &mut Vec<Input>) {
        while let Ok(q) = self.joined.try_recv() {
            self.queues.push(q);
        }
        let n = self.queues.len();
        if n == 0 {
            return;
        }
        let first = self.next % n;
        self.next = first + 1;
        let mut spent = vec![0u32; n];
        let mut open = vec![true; n];
        let mut gone = Vec::new();
        let mut total = 0u32;
        'rounds: while open.iter().any(|&o| o) {
            for k in 0..n {
                let i = (first + k) % n;
                if !open[i] {
                    continue;
                }
                match self.queues[i].try_recv() {
                    Ok(input) => {
                        let cost = cost(&input);
                        if matches!(input, Input::Disconnected { .. }) {
                            open[i] = false;
                            gone.push(i);
                        }
                        out.push(input);
                        spent[i] += cost;
                        total += cost;
                        open[i] &= spent[i] < CLIENT_BUDGET;
                        if total >= LOOP_BUDGET {
                            break 'rounds;
                        }
                    }
                    Err(TryRecvError::Empty) => open[i] = false,
                    Err(TryRecvError::Disconnected) => {
                        open[i] = false;
                        gone.push(i);
                    }
                }
            }
        }
        gone.sort_unstable();
        for i in gone.into_iter().rev() {
            self.queues.swap_remove(i);
        }
    }

    /// Clients whose queues the inbox holds.
    pub fn clients(&self) -> usize {
        self.queues.len()
    }
}

fn cost(input: &Input) -> u32 {
    match input {
        Input::Record { record: Ok(r), .. } => r.cost(),
        Input::Record { record: Err(_), .. } => 1,
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use std::sync::mpsc::{Sender, channel, sync_channel};
    use std::time::Instant;

    use super::*;
    use crate::app::server::INCOMING_RECORDS;
    use crate::engine::ClientId;
    use crate::protocol::{Query, Record};

    fn record(id: ClientId, r: Record) -> Input {
        Input::Record {
            id,
            at: Instant::now(),
            col: 1,
            record: Ok(r),
        }
    }

    fn inbox() -> (Sender<Receiver<Input>>, Inbox) {
        let (joined_tx, joined) = channel();
        (joined_tx, Inbox::new(joined))
    }

    fn id_of(i: &Input) -> ClientId {
        match i {
            Input::Record { id, .. } | Input::Disconnected { id } => *id,
            _ => 0,
        }
    }

    #[test]
    fn the_inbox_takes_a_fair_share_from_each_client() {
        let (joined_tx, mut inbox) = inbox();
        let (flood, q1) = sync_channel(INCOMING_RECORDS);
        let (calm, q2) = sync_channel(INCOMING_RECORDS);
        joined_tx.send(q1).unwrap();
        joined_tx.send(q2).unwrap();
        for _ in 0..INCOMING_RECORDS {
            flood.send(record(1, Record::Query(Query::Stats))).unwrap();
        }
        calm.send(record(2, Record::Query(Query::State))).unwrap();
        calm.send(Input::Disconnected { id: 2 }).unwrap();
        let mut out = Vec::new();
        inbox.take(&mut out);
        // The flood gets its budget (16 queries), the other client all it sent.
        let from = |id| out.iter().filter(|i| id_of(i) == id).count();
        assert_eq!(from(1) as u32, CLIENT_BUDGET / 16);
        assert_eq!(from(2), 2);
        // The client that left is gone from the inbox.
        assert_eq!(inbox.clients(), 1);
        let mut out = Vec::new();
        inbox.take(&mut out);
        assert_eq!(out.len() as u32, CLIENT_BUDGET / 16);
    }

    #[test]
    fn the_loop_budget_bounds_all_clients_together() {
        let (joined_tx, mut inbox) = inbox();
        let mut senders = Vec::new();
        for id in 0..40 {
            let (tx, q) = sync_channel(INCOMING_RECORDS);
            for _ in 0..100 {
                tx.send(record(id, Record::Query(Query::Stats))).unwrap();
            }
            senders.push(tx);
            joined_tx.send(q).unwrap();
        }
        let mut out = Vec::new();
        inbox.take(&mut out);
        assert_eq!(out.len() as u32, LOOP_BUDGET / 16);
        // Round robin: no client got more than one more than another.
        let counts: Vec<usize> = (0..40)
            .map(|id| out.iter().filter(|i| id_of(i) == id).count())
            .collect();
        let (lo, hi) = (counts.iter().min(), counts.iter().max());
        assert!(hi.unwrap() - lo.unwrap() <= 1, "{counts:?}");
    }
}
