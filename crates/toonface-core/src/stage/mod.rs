//! A stage: the faces on one clock, their clients, one protocol and one
//! frame.
//!
//! Each face is an [`Engine`] of its own (its layers, idle life with its
//! own seed, speech, BML). The stage owns the clients (`clients`: each
//! one's sink, settings and the face it addresses), routes each client's
//! records to the face it addresses (`! face NAME`, the first at first; a
//! BML block's `characterId`), delivers the faces' replies, answers
//! `? faces`, poses every face in its place into one [`Scene`], and turns
//! the faces that listen toward the one that speaks. One face fills the
//! frame.

mod clients;
pub mod file;
mod input;
mod layout;
mod route;

use std::time::Instant;

use crate::engine::idle::IdleOptions;
use crate::engine::{ClientId, Engine, FrameRequest};
use crate::face::Face;
use crate::geometry::{Scene, View};
use crate::protocol::Setting;
use crate::protocol::json::{Answer, FaceInfo};
use crate::protocol::reply::Reply;
use crate::protocol::setting::Attend;
use crate::speech::{SpeechOptions, ToPort, Voice};
use clients::Clients;
pub use clients::ReplySink;
pub use input::Input;
pub use layout::{Place, direction, side_by_side};

/// One face on the stage.
#[derive(Debug)]
pub struct Actor<'f> {
    pub name: String,
    pub place: Place,
    pub engine: Engine<'f>,
    pub attend: Attend,
}

/// A face as a stage is made of it: its name, its face, its place, its
/// own voice and whom it attends to.
#[derive(Debug, Clone)]
pub struct Member {
    pub name: String,
    pub face: Face,
    pub place: Place,
    pub voice: Voice,
    pub attend: Attend,
}

impl Member {
    /// Faces with their names, side by side, attending to whoever speaks.
    pub fn side_by_side(cast: Vec<(String, Face)>) -> Vec<Member> {
        let places = side_by_side(cast.len());
        cast.into_iter()
            .zip(places)
            .map(|((name, face), place)| Member {
                name,
                face,
                place,
                voice: Voice::default(),
                attend: Attend::Auto,
            })
            .collect()
    }
}

/// The faces, who addresses which, and the frame they make together.
#[derive(Debug)]
pub struct Stage<'f> {
    actors: Vec<Actor<'f>>,
    clients: Clients,
    scratch: Scene,
}

/// Why a stage cannot be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StageError {
    #[error("two faces are named {0:?}; every face on a stage needs a name of its own")]
    Duplicate(String),
    #[error("a stage needs at least one face")]
    Empty,
    #[error("faces {0:?} and {1:?} overlap; each face needs a place of its own")]
    Overlap(String, String),
}

impl<'f> Stage<'f> {
    /// A stage of these faces (the first is the one clients address at
    /// first, and the one the synthesizer's port speaks for).
    pub fn new(actors: Vec<Actor<'f>>) -> Result<Stage<'f>, StageError> {
        if actors.is_empty() {
            return Err(StageError::Empty);
        }
        for (i, a) in actors.iter().enumerate() {
            if actors[..i].iter().any(|b| b.name == a.name) {
                return Err(StageError::Duplicate(a.name.clone()));
            }
            if let Some(b) = actors[..i].iter().find(|b| b.place.overlaps(a.place)) {
                return Err(StageError::Overlap(b.name.clone(), a.name.clone()));
            }
        }
        let mut actors = actors;
        for a in &mut actors {
            a.engine.set_name(&a.name);
        }
        let mut stage = Stage {
            actors,
            clients: Clients::default(),
            scratch: Scene::default(),
        };
        stage.name_targets();
        Ok(stage)
    }

    /// A stage of `cast`, each face's engine made with its own speech
    /// options (`speech[k]`, or the last given) and idle life with a seed
    /// of its own per face.
    pub fn cast(
        cast: &'f [Member],
        loop_us: u64,
        speech: &[SpeechOptions],
        idle: &IdleOptions,
        start: Instant,
    ) -> Result<Stage<'f>, StageError> {
        let actors = cast
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let speech = speech.get(k).or(speech.last()).cloned().unwrap_or_default();
                let mut engine = Engine::new(&m.face, loop_us, speech, start);
                engine.set_idle(IdleOptions {
                    seed: idle.seed.wrapping_add(k as u64),
                    ..idle.clone()
                });
                Actor {
                    name: m.name.clone(),
                    place: m.place,
                    engine,
                    attend: m.attend.clone(),
                }
            })
            .collect();
        Stage::new(actors)
    }

    /// Speech options for a stage whose first face alone speaks through
    /// the synthesizer (the others' mouths follow the estimate).
    pub fn lead_speaks(speech: &SpeechOptions) -> [SpeechOptions; 2] {
        let silent = SpeechOptions {
            synthesizer: None,
            phonemes: false,
            ..speech.clone()
        };
        [speech.clone(), silent]
    }

    /// One face, as the engine alone.
    pub fn single(name: &str, engine: Engine<'f>) -> Stage<'f> {
        let actor = Actor {
            name: name.to_string(),
            place: Place::WHOLE,
            engine,
            attend: Attend::Auto,
        };
        Stage {
            actors: vec![actor],
            clients: Clients::default(),
            scratch: Scene::default(),
        }
    }

    pub fn actors(&self) -> &[Actor<'f>] {
        &self.actors
    }

    pub fn actors_mut(&mut self) -> &mut [Actor<'f>] {
        &mut self.actors
    }

    /// The first face's engine: the loop's clock and statistics.
    pub fn lead(&self) -> &Engine<'f> {
        &self.actors[0].engine
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.actors.iter().position(|a| a.name == name)
    }

    /// The faces' names, as errors and titles list them.
    pub fn names(&self) -> String {
        let names: Vec<&str> = self.actors.iter().map(|a| a.name.as_str()).collect();
        names.join(", ")
    }

    /// Each face's BML gaze targets: every other face, where the layout
    /// puts it as seen from that face.
    fn name_targets(&mut self) {
        let places: Vec<(String, Place)> = self
            .actors
            .iter()
            .map(|a| (a.name.clone(), a.place))
            .collect();
        for a in &mut self.actors {
            for (name, place) in &places {
                if *name != a.name {
                    let d = direction(a.place, *place, layout::ASPECT);
                    a.engine.set_target(name, Some(d));
                }
            }
        }
    }

    /// One loop at `now` for every face: the inputs taken in the order
    /// they came, attention turned, each face stepped and posed in its
    /// place into `scene`. Returns what each face says to its synthesizer
    /// (face `k`'s at `k`).
    pub fn tick(
        &mut self,
        now: Instant,
        inputs: impl IntoIterator<Item = Input>,
        view: View,
        scene: &mut Scene,
    ) -> Vec<Vec<ToPort>> {
        // Listeners turn to whoever spoke as the loop began.
        let speaking: Vec<bool> = self.actors.iter().map(|a| a.engine.speaking()).collect();
        for a in &mut self.actors {
            a.engine.begin(now);
        }
        for input in inputs {
            self.take(input);
        }
        self.attention(&speaking);
        let said = self.place_faces(view, scene, |engine, cell, scene| engine.step(cell, scene));
        for a in &mut self.actors {
            for reply in a.engine.replies() {
                self.clients.deliver(reply);
            }
        }
        said
    }

    /// Poses every face as it is now for `view` (a frame at another size
    /// than the loop's).
    pub fn pose(&mut self, view: View, scene: &mut Scene) {
        self.place_faces(view, scene, |engine, cell, scene| engine.pose(cell, scene));
    }

    /// Poses each face into `scene` in its place with `pose` (given the
    /// face's engine, its cell of `view` and a scene to pose it into);
    /// returns what `pose` returned for each face. One face fills the
    /// frame and is posed straight into `scene`.
    fn place_faces<T>(
        &mut self,
        view: View,
        scene: &mut Scene,
        mut pose: impl FnMut(&mut Engine<'f>, View, &mut Scene) -> T,
    ) -> Vec<T> {
        if let [only] = self.actors.as_mut_slice() {
            return vec![pose(&mut only.engine, view, scene)];
        }
        scene.clear();
        let mut out = Vec::with_capacity(self.actors.len());
        for a in &mut self.actors {
            let (cell, offset) = a.place.cell(view);
            out.push(pose(&mut a.engine, cell, &mut self.scratch));
            scene.append_placed(&self.scratch, offset);
        }
        scene.projection.width = view.width;
        scene.projection.height = view.height;
        out
    }

    /// `? faces`.
    fn faces(&self, selected: usize) -> Vec<FaceInfo> {
        let speaking: Vec<bool> = self.actors.iter().map(|a| a.engine.speaking()).collect();
        self.actors
            .iter()
            .enumerate()
            .map(|(k, a)| FaceInfo {
                name: a.name.clone(),
                title: a.engine.face().name().to_string(),
                place: [a.place.x, a.place.y, a.place.width, a.place.height],
                speaking: a.engine.speaking(),
                attend: Setting::Attend(a.attend.clone()).to_string()["attend ".len()..]
                    .to_string(),
                attending: self
                    .attended(k, &speaking)
                    .map(|j| self.actors[j].name.clone()),
                addressed: k == selected,
            })
            .collect()
    }

    /// The face face `k` looks at, if any, when the faces that speak are
    /// those `speaking` says.
    fn attended(&self, k: usize, speaking: &[bool]) -> Option<usize> {
        match &self.actors[k].attend {
            Attend::Off => None,
            Attend::Face(name) => self.index(name).filter(|&j| j != k),
            Attend::Auto if speaking[k] => None,
            Attend::Auto => (0..self.actors.len()).find(|&j| j != k && speaking[j]),
        }
    }

    /// Turns each face toward the face it attends to (or back to the
    /// viewer).
    fn attention(&mut self, speaking: &[bool]) {
        if self.actors.len() < 2 {
            return;
        }
        let at: Vec<Option<(f32, f32)>> = (0..self.actors.len())
            .map(|k| {
                let j = self.attended(k, speaking)?;
                Some(direction(
                    self.actors[k].place,
                    self.actors[j].place,
                    layout::ASPECT,
                ))
            })
            .collect();
        for (a, d) in self.actors.iter_mut().zip(at) {
            a.engine.attend(d);
        }
    }

    // The engine's loop interface, for the first face or for all.

    pub fn start_loops(&mut self, start: Instant) {
        for a in &mut self.actors {
            a.engine.start_loops(start);
        }
    }

    pub fn deadline(&self) -> Instant {
        self.lead().deadline()
    }

    pub fn frame(&self) -> u64 {
        self.lead().frame()
    }

    pub fn late(&self) -> u64 {
        self.lead().late()
    }

    pub fn busy(&self) -> bool {
        self.actors.iter().any(|a| a.engine.busy())
    }

    /// Ends the loop: every face's frame was finished at `now`; each
    /// watched face's state goes to its watchers.
    pub fn frame_done(&mut self, now: Instant, render_ms: Option<f64>) {
        for (k, a) in self.actors.iter_mut().enumerate() {
            if self.clients.watched(k) {
                let mut state = Answer::State(a.engine.state());
                self.clients.complete(&mut state);
                self.clients.send_watched(k, &Reply::Json(Box::new(state)));
            }
            a.engine.frame_done(now, render_ms);
        }
    }

    /// How many clients are connected.
    pub fn clients(&self) -> usize {
        self.clients.len()
    }

    /// The oldest `? frame` request of any face.
    pub fn take_frame_request(&mut self) -> Option<FrameRequest> {
        self.actors
            .iter_mut()
            .find_map(|a| a.engine.take_frame_request())
    }

    /// Sends `reply` to `client`, if it is still connected (a rendered
    /// `? frame`).
    pub fn answer(&self, client: ClientId, reply: Reply) {
        self.clients.send(client, &reply);
    }
}

#[cfg(test)]
mod tests;
