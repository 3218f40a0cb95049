// Sh3dCheck: reads and writes Sweet Home 3D (.sh3d) homes with Sweet Home 3D's own
// jar, so EditRoom's .sh3d import/export can be checked against the real implementation.
//
//   read  FILE.sh3d [--load-models]
//                            load FILE with Sweet Home 3D's reader, print one JSON object;
//                            with --load-models also load each piece's 3D model with
//                            ModelManager (see loadModels) and add modelLoaded,
//                            modelTriangles, modelError to each piece
//   write OUT.sh3d [--group] build a two-room home from the default furniture catalog,
//                            save it with HomeFileRecorder (serialized "Home" + "Home.xml"),
//                            read it back and print the same JSON as `read`
//   write OUT.sh3d --levels  a two-level home instead: the same room outline on the ground
//                            floor (a bed and a wardrobe) and upstairs (a desk)
//
// Run it through tests/sh3d/run.sh, which compiles this file and sets the classpath.
// All lengths are Sweet Home 3D centimetres, angles radians (HomePieceOfFurniture#getAngle).
//
// Reading uses HomeFileRecorder(0, false, null, false, /*preferXmlEntry*/ true): without the
// preferXmlEntry flag DefaultHomeInputStream gets no HomeXMLHandler, never looks at Home.xml
// and fails with 'Missing entry "Home" or "Home.xml"' on a zip that only holds Home.xml.
// With the flag, Home.xml is read in priority when present (the serialized Home otherwise).
// Writing with the same flag is what makes HomeFileRecorder add the Home.xml entry.

import java.io.File;
import java.io.PrintStream;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Enumeration;
import java.util.IdentityHashMap;
import java.util.List;
import java.util.Map;
import java.util.concurrent.ExecutionException;
import java.util.concurrent.FutureTask;
import java.util.concurrent.TimeUnit;
import java.util.concurrent.TimeoutException;
import java.util.zip.ZipFile;

import javax.media.j3d.BranchGroup;
import javax.media.j3d.Geometry;
import javax.media.j3d.GeometryArray;
import javax.media.j3d.GeometryStripArray;
import javax.media.j3d.Group;
import javax.media.j3d.IndexedGeometryArray;
import javax.media.j3d.IndexedGeometryStripArray;
import javax.media.j3d.IndexedQuadArray;
import javax.media.j3d.IndexedTriangleArray;
import javax.media.j3d.IndexedTriangleFanArray;
import javax.media.j3d.IndexedTriangleStripArray;
import javax.media.j3d.Link;
import javax.media.j3d.Node;
import javax.media.j3d.QuadArray;
import javax.media.j3d.Shape3D;
import javax.media.j3d.TriangleArray;
import javax.media.j3d.TriangleFanArray;
import javax.media.j3d.TriangleStripArray;

import com.eteks.sweethome3d.j3d.ModelManager;

import com.eteks.sweethome3d.io.DefaultUserPreferences;
import com.eteks.sweethome3d.io.HomeFileRecorder;
import com.eteks.sweethome3d.model.CatalogPieceOfFurniture;
import com.eteks.sweethome3d.model.Content;
import com.eteks.sweethome3d.model.DamagedHomeRecorderException;
import com.eteks.sweethome3d.model.DoorOrWindow;
import com.eteks.sweethome3d.model.FurnitureCategory;
import com.eteks.sweethome3d.model.Home;
import com.eteks.sweethome3d.model.HomeDoorOrWindow;
import com.eteks.sweethome3d.model.HomeFurnitureGroup;
import com.eteks.sweethome3d.model.HomeLight;
import com.eteks.sweethome3d.model.HomePieceOfFurniture;
import com.eteks.sweethome3d.model.Level;
import com.eteks.sweethome3d.model.Light;
import com.eteks.sweethome3d.model.Room;
import com.eteks.sweethome3d.model.UserPreferences;
import com.eteks.sweethome3d.model.Wall;
import com.eteks.sweethome3d.tools.URLContent;

public class Sh3dCheck {
  private static final float PI = (float) Math.PI;

  public static void main(String[] args) {
    if (args.length < 2 || !(args[0].equals("read") || args[0].equals("write"))) {
      System.err.println("usage: Sh3dCheck read FILE.sh3d [--load-models] | write OUT.sh3d [--group]");
      System.exit(2);
    }
    String step = args[0];
    try {
      if (args[0].equals("read")) {
        File f = new File(args[1]);
        if (!f.isFile()) {
          throw new IllegalArgumentException("no such file: " + args[1]);
        }
        Home home = readHome(args[1]);
        if (Arrays.asList(args).subList(2, args.length).contains("--load-models")) {
          step = "load models";
          long start = System.nanoTime();
          Map<HomePieceOfFurniture, String> extra = loadModels(home);
          long millis = (System.nanoTime() - start) / 1000000L;
          String json = toJson(home, extra);
          System.out.println(json.substring(0, json.length() - 1) + ", \"modelLoadMillis\": " + millis + "}");
          System.out.flush();
          // Java 3D may leave non-daemon threads (and a stuck loader thread) behind.
          System.exit(0);
        }
        System.out.println(toJson(home));
      } else {
        boolean group = args.length > 2 && args[2].equals("--group");
        boolean levels = args.length > 2 && args[2].equals("--levels");
        step = "write";
        UserPreferences prefs = new DefaultUserPreferences();
        Home home = levels ? buildTwoLevelHome(prefs) : buildHome(prefs, group);
        new HomeFileRecorder(9, false, prefs, false, true).writeHome(home, args[1]);
        step = "check";
        try (ZipFile zip = new ZipFile(args[1])) {
          if (zip.getEntry("Home.xml") == null) {
            throw new IllegalStateException("written file has no Home.xml entry");
          }
        }
        step = "read back";
        System.out.println(toJson(readHome(args[1])));
      }
    } catch (Throwable t) {
      // One line on stderr; include the causes, they carry the useful part
      // (e.g. SAXException line/column, "Invalid content ..." for bad model entries).
      StringBuilder msg = new StringBuilder("Sh3dCheck " + step + " failed: " + t);
      if (t instanceof DamagedHomeRecorderException) {
        // Thrown when Home.xml names content (model, icon, texture image...) that is not
        // an entry of the zip nor a readable URL.
        msg.append(" (invalid content:");
        for (Content c : ((DamagedHomeRecorderException) t).getInvalidContent()) {
          msg.append(' ').append(c instanceof URLContent ? ((URLContent) c).getURL().toString() : String.valueOf(c));
        }
        msg.append(')');
      }
      for (Throwable c = t.getCause(); c != null && c != c.getCause(); c = c.getCause()) {
        msg.append(" <- ").append(c);
      }
      System.err.println(msg.toString().replace('\n', ' ').replace('\r', ' '));
      if (System.getenv("SH3D_CHECK_TRACE") != null) {
        t.printStackTrace();
      }
      System.exit(1);
    }
  }

  static Home readHome(String path) throws Exception {
    // preferXmlEntry = true: accept (and prefer) the Home.xml entry; see header comment.
    return new HomeFileRecorder(0, false, null, false, true).readHome(path);
  }

  // ---------------------------------------------------------------- models

  /** Seconds one piece's model may take to load (env SH3D_MODEL_TIMEOUT_S, default 60). */
  static long modelTimeoutSeconds() {
    String s = System.getenv("SH3D_MODEL_TIMEOUT_S");
    try {
      return s == null || s.isEmpty() ? 60 : Math.max(1, Long.parseLong(s.trim()));
    } catch (NumberFormatException e) {
      return 60;
    }
  }

  /**
   * Loads the model of every (flattened) piece with Sweet Home 3D's own model loading,
   * ModelManager.getInstance().loadModel(Content): the synchronous public variant that the
   * application's importers use, which tries its OBJ, DAE, 3DS and LWS loaders in turn on
   * the content (here a HomeURLContent with a jar:file:...!/entry URL) and throws an
   * IOException when none accepts it. It works headless: it builds a scene graph only and
   * opens no Canvas3D/universe. Each load runs in its own daemon thread with a timeout so
   * that one failing or hanging piece does not stop the others; System.out is sent to
   * stderr meanwhile so that anything Java 3D prints cannot spoil the JSON on stdout.
   * Returns, per piece, the JSON members to append to its object.
   */
  static Map<HomePieceOfFurniture, String> loadModels(Home home) {
    Map<HomePieceOfFurniture, String> extra = new IdentityHashMap<HomePieceOfFurniture, String>();
    List<HomePieceOfFurniture> flat = new ArrayList<HomePieceOfFurniture>();
    flatten(home.getFurniture(), flat);
    long timeout = modelTimeoutSeconds();
    PrintStream out = System.out;
    System.setOut(System.err);
    try {
      initJava3D();
      for (HomePieceOfFurniture p : flat) {
        final Content model = p.getModel();
        StringBuilder sb = new StringBuilder();
        if (model == null) {
          sb.append(", \"modelLoaded\": false, \"modelError\": \"no model\"");
          extra.put(p, sb.toString());
          continue;
        }
        FutureTask<BranchGroup> task = new FutureTask<BranchGroup>(() -> ModelManager.getInstance().loadModel(model));
        Thread thread = new Thread(task, "Sh3dCheck model loader");
        thread.setDaemon(true);
        thread.start();
        try {
          BranchGroup root = task.get(timeout, TimeUnit.SECONDS);
          if (root == null) {
            throw new IllegalStateException("ModelManager returned no scene");
          }
          sb.append(", \"modelLoaded\": true");
          try {
            long[] triangles = {0};
            countTriangles(root, triangles);
            sb.append(", \"modelTriangles\": ").append(triangles[0]);
          } catch (RuntimeException e) {
            // e.g. CapabilityNotSetException on a compiled graph: leave the count out.
          }
        } catch (TimeoutException e) {
          task.cancel(true);
          sb.append(", \"modelLoaded\": false, \"modelError\": ")
              .append(str("timed out after " + timeout + " s"));
        } catch (ExecutionException e) {
          sb.append(", \"modelLoaded\": false, \"modelError\": ").append(asciiStr(describe(e.getCause())));
        } catch (Throwable t) {
          sb.append(", \"modelLoaded\": false, \"modelError\": ").append(asciiStr(describe(t)));
        }
        extra.put(p, sb.toString());
      }
    } finally {
      System.setOut(out);
    }
    return extra;
  }

  /**
   * Java 3D 1.5.2 (Debian libjava3d-java) refuses any scene graph group headless:
   * VirtualUniverse's static initializer throws HeadlessException when
   * GraphicsEnvironment.isHeadless(), and every Group node (BranchGroup, TransformGroup)
   * needs that class, so ModelManager fails with "ExceptionInInitializerError <-
   * HeadlessException" on every model. Work-around: initialize VirtualUniverse once while
   * GraphicsEnvironment's cached "headless" flag reads false, then put it back. Nothing
   * else in that initializer needs a display (MasterControl starts no thread until a
   * universe goes live; run.sh selects the no-op renderer, -Dj3d.rend=noop, so no OpenGL
   * library is needed). Needs --add-opens java.desktop/java.awt=ALL-UNNAMED (run.sh).
   */
  static void initJava3D() {
    try {
      java.lang.reflect.Field headless = java.awt.GraphicsEnvironment.class.getDeclaredField("headless");
      headless.setAccessible(true);
      java.awt.GraphicsEnvironment.isHeadless(); // makes sure the flag is computed first
      Object previous = headless.get(null);
      headless.set(null, Boolean.FALSE);
      try {
        Class.forName("javax.media.j3d.VirtualUniverse");
      } finally {
        headless.set(null, previous);
      }
    } catch (Throwable t) {
      // Not fatal here: each piece then reports the loading error as its modelError.
      System.err.println("Sh3dCheck: Java 3D headless initialization failed: " + describe(t));
    }
  }

  static String describe(Throwable t) {
    if (t == null) {
      return "unknown error";
    }
    StringBuilder msg = new StringBuilder(t.toString());
    for (Throwable c = t.getCause(); c != null && c != c.getCause(); c = c.getCause()) {
      msg.append(" <- ").append(c);
    }
    return msg.toString().replace('\n', ' ').replace('\r', ' ');
  }

  /** Adds to count[0] the triangles of all Shape3D geometries under node (quads count 2). */
  static void countTriangles(Node node, long[] count) {
    if (node instanceof Group) {
      Enumeration<?> children = ((Group) node).getAllChildren();
      while (children.hasMoreElements()) {
        countTriangles((Node) children.nextElement(), count);
      }
    } else if (node instanceof Link) {
      if (((Link) node).getSharedGroup() != null) {
        countTriangles(((Link) node).getSharedGroup(), count);
      }
    } else if (node instanceof Shape3D) {
      Shape3D shape = (Shape3D) node;
      for (int i = 0; i < shape.numGeometries(); i++) {
        count[0] += triangles(shape.getGeometry(i));
      }
    }
  }

  static long triangles(Geometry g) {
    if (g instanceof IndexedGeometryStripArray) { // before IndexedGeometryArray, its superclass
      if (!(g instanceof IndexedTriangleStripArray || g instanceof IndexedTriangleFanArray)) {
        return 0; // IndexedLineStripArray
      }
      IndexedGeometryStripArray a = (IndexedGeometryStripArray) g;
      int[] counts = new int[a.getNumStrips()];
      a.getStripIndexCounts(counts);
      return stripTriangles(counts);
    } else if (g instanceof GeometryStripArray) {
      if (!(g instanceof TriangleStripArray || g instanceof TriangleFanArray)) {
        return 0; // LineStripArray
      }
      GeometryStripArray a = (GeometryStripArray) g;
      int[] counts = new int[a.getNumStrips()];
      a.getStripVertexCounts(counts);
      return stripTriangles(counts);
    } else if (g instanceof IndexedTriangleArray) {
      return ((IndexedGeometryArray) g).getValidIndexCount() / 3;
    } else if (g instanceof IndexedQuadArray) {
      return ((IndexedGeometryArray) g).getValidIndexCount() / 4 * 2;
    } else if (g instanceof TriangleArray) {
      return ((GeometryArray) g).getValidVertexCount() / 3;
    } else if (g instanceof QuadArray) {
      return ((GeometryArray) g).getValidVertexCount() / 4 * 2;
    }
    return 0; // points, lines, Text3D, Raster...
  }

  static long stripTriangles(int[] counts) {
    long n = 0;
    for (int c : counts) {
      n += Math.max(0, c - 2);
    }
    return n;
  }

  // ---------------------------------------------------------------- write

  static CatalogPieceOfFurniture catalogPiece(UserPreferences prefs, String id) {
    for (FurnitureCategory category : prefs.getFurnitureCatalog().getCategories()) {
      for (CatalogPieceOfFurniture piece : category.getFurniture()) {
        if (id.equals(piece.getId())) {
          return piece;
        }
      }
    }
    throw new IllegalStateException("piece " + id + " not found in Sweet Home 3D's default furniture catalog");
  }

  static HomePieceOfFurniture piece(UserPreferences prefs, String id, float x, float y, float angle) {
    CatalogPieceOfFurniture c = catalogPiece(prefs, id);
    HomePieceOfFurniture p;
    if (c instanceof DoorOrWindow) {
      p = new HomeDoorOrWindow((DoorOrWindow) c);
    } else if (c instanceof Light) {
      p = new HomeLight((Light) c);
    } else {
      p = new HomePieceOfFurniture(c);
    }
    p.setX(x);
    p.setY(y);
    p.setAngle(angle);
    return p;
  }

  static Wall wall(Home home, float xs, float ys, float xe, float ye, float thickness, float height) {
    Wall w = new Wall(xs, ys, xe, ye, thickness, height);
    home.addWall(w);
    return w;
  }

  static void join(Wall a, Wall b) { // a's end meets b's start
    a.setWallAtEnd(b);
    b.setWallAtStart(a);
  }

  /**
   * Plan (cm, x right, y down, wall centre lines, 10 cm thick, 250 cm high):
   *
   *   (0,0) ---------------- (600,0) --------------- (1000,0)
   *     |  Living room (L)      |      Bedroom           |
   *     |                      door                      |
   *     |        (350,350) ---(600,350)--------------(1000,350)
   *     |           |
   *   (0,600) ---(350,600)
   *
   * Room floors follow the inner faces of the walls (5 cm inside the centre lines).
   */
  static Home buildHome(UserPreferences prefs, boolean group) {
    float t = 10f;
    float h = 250f;
    Home home = new Home(h);

    Wall w1 = wall(home, 0, 0, 1000, 0, t, h);
    Wall w2 = wall(home, 1000, 0, 1000, 350, t, h);
    Wall w3 = wall(home, 1000, 350, 350, 350, t, h);
    Wall w4 = wall(home, 350, 350, 350, 600, t, h);
    Wall w5 = wall(home, 350, 600, 0, 600, t, h);
    Wall w6 = wall(home, 0, 600, 0, 0, t, h);
    join(w1, w2);
    join(w2, w3);
    join(w3, w4);
    join(w4, w5);
    join(w5, w6);
    join(w6, w1);
    wall(home, 600, 5, 600, 345, t, h); // partition living room / bedroom

    Room living = new Room(new float[][] {
        {5, 5}, {595, 5}, {595, 345}, {345, 345}, {345, 595}, {5, 595}});
    living.setName("Living room");
    living.setAreaVisible(true);
    home.addRoom(living);
    Room bedroom = new Room(new float[][] {{605, 5}, {995, 5}, {995, 345}, {605, 345}});
    bedroom.setName("Bedroom");
    bedroom.setAreaVisible(true);
    home.addRoom(bedroom);

    // Doors and windows, centred on the wall centre lines.
    home.addPieceOfFurniture(piece(prefs, "eTeks#door", 600, 175, PI / 2));
    home.addPieceOfFurniture(piece(prefs, "eTeks#frontDoor", 0, 470, 3 * PI / 2));
    home.addPieceOfFurniture(piece(prefs, "eTeks#window85x163", 800, 0, 0));
    home.addPieceOfFurniture(piece(prefs, "eTeks#doubleWindow126x163", 300, 0, 0));

    // Bedroom: bed headboard against the east wall, nightstands either side, lamp on one.
    home.addPieceOfFurniture(piece(prefs, "eTeks#bed140x190", 891, 175, PI / 2));
    home.addPieceOfFurniture(piece(prefs, "eTeks#bedsideTable", 974, 75, PI / 2));
    home.addPieceOfFurniture(piece(prefs, "eTeks#bedsideTable", 974, 275, PI / 2));
    HomePieceOfFurniture lamp = piece(prefs, "eTeks#lamp", 974, 75, 0.3f);
    lamp.setElevation(50); // on the nightstand (50 cm high)
    home.addPieceOfFurniture(lamp);
    home.addPieceOfFurniture(piece(prefs, "eTeks#wardrobe", 690, 318, PI)); // back to south wall

    // Living room: sofa on the west wall facing a TV unit, coffee table between,
    // armchair turned 45 degrees in the north-east corner, dining set in the south wing.
    home.addPieceOfFurniture(piece(prefs, "eTeks#sofa2", 50, 200, 3 * PI / 2));
    home.addPieceOfFurniture(piece(prefs, "eTeks#coffeeTable", 150, 200, PI / 2));
    home.addPieceOfFurniture(piece(prefs, "eTeks#tvUnit", 300, 200, PI / 2));
    HomePieceOfFurniture tv = piece(prefs, "eTeks#flatTV", 305, 200, PI / 2);
    tv.setElevation(93); // on the TV unit
    home.addPieceOfFurniture(tv);
    home.addPieceOfFurniture(piece(prefs, "eTeks#armchair", 535, 65, PI / 4));
    home.addPieceOfFurniture(piece(prefs, "eTeks#plant", 560, 300, 0.5f));

    List<HomePieceOfFurniture> dining = new ArrayList<HomePieceOfFurniture>(Arrays.asList(
        piece(prefs, "eTeks#table", 175, 470, 0),
        piece(prefs, "eTeks#chair", 135, 412, 0),
        piece(prefs, "eTeks#chair", 215, 412, 0),
        piece(prefs, "eTeks#chair", 135, 528, PI),
        piece(prefs, "eTeks#chair", 215, 528, PI)));
    if (group) {
      home.addPieceOfFurniture(new HomeFurnitureGroup(dining, "Dining set"));
    } else {
      for (HomePieceOfFurniture p : dining) {
        home.addPieceOfFurniture(p);
      }
    }
    HomePieceOfFurniture pendant = piece(prefs, "eTeks#pendantLamp", 175, 470, 0);
    pendant.setElevation(h - pendant.getHeight()); // hanging from the ceiling
    home.addPieceOfFurniture(pendant);
    return home;
  }

  /**
   * Two levels with the same 400 x 300 cm outline (walls on both): the ground floor's bedroom
   * holds a bed and a wardrobe, the upstairs study a desk. A tool that matches a room by its
   * floor alone confuses them.
   */
  static Home buildTwoLevelHome(UserPreferences prefs) {
    Home home = new Home(250f);
    Level ground = new Level("Ground floor", 0, 12, 250);
    Level upstairs = new Level("Upstairs", 250, 12, 250);
    home.addLevel(ground);
    home.addLevel(upstairs);
    for (Level level : new Level[] {ground, upstairs}) {
      home.setSelectedLevel(level);
      Wall[] w = {wall(home, -5, -5, 405, -5, 10, 250), wall(home, 405, -5, 405, 305, 10, 250),
          wall(home, 405, 305, -5, 305, 10, 250), wall(home, -5, 305, -5, -5, 10, 250)};
      for (int i = 0; i < 4; i++) {
        join(w[i], w[(i + 1) % 4]);
      }
      Room room = new Room(new float[][] {{0, 0}, {400, 0}, {400, 300}, {0, 300}});
      room.setName(level == ground ? "Bedroom" : "Study");
      home.addRoom(room);
      if (level == ground) {
        home.addPieceOfFurniture(piece(prefs, "eTeks#bed140x190", 200, 150, 0));
        home.addPieceOfFurniture(piece(prefs, "eTeks#wardrobe", 330, 40, PI));
      } else {
        home.addPieceOfFurniture(piece(prefs, "eTeks#desk", 100, 250, 0));
      }
    }
    home.setSelectedLevel(ground);
    return home;
  }

  // ---------------------------------------------------------------- JSON

  static String toJson(Home home) {
    return toJson(home, null);
  }

  /** extra: per piece, JSON members (", \"k\": v...") appended to its object; may be null. */
  static String toJson(Home home, Map<HomePieceOfFurniture, String> extra) {
    StringBuilder sb = new StringBuilder();
    sb.append("{\"wallHeight\": ").append(num(home.getWallHeight()));
    sb.append(", \"rooms\": [");
    boolean first = true;
    for (Room room : home.getRooms()) {
      sb.append(first ? "" : ", ");
      first = false;
      sb.append("{\"name\": ").append(str(room.getName()))
          .append(", \"level\": ").append(str(room.getLevel() == null ? null : room.getLevel().getName()))
          .append(", \"points\": [");
      float[][] points = room.getPoints();
      for (int i = 0; i < points.length; i++) {
        sb.append(i == 0 ? "" : ", ")
            .append('[').append(num(points[i][0])).append(", ").append(num(points[i][1])).append(']');
      }
      sb.append("]}");
    }
    sb.append("], \"walls\": ").append(home.getWalls().size());
    sb.append(", \"furniture\": [");
    List<HomePieceOfFurniture> flat = new ArrayList<HomePieceOfFurniture>();
    flatten(home.getFurniture(), flat);
    for (int i = 0; i < flat.size(); i++) {
      HomePieceOfFurniture p = flat.get(i);
      sb.append(i == 0 ? "" : ", ");
      sb.append("{\"name\": ").append(str(p.getName()))
          .append(", \"catalogId\": ").append(str(p.getCatalogId()))
          .append(", \"level\": ").append(str(p.getLevel() == null ? null : p.getLevel().getName()))
          .append(", \"x\": ").append(num(p.getX()))
          .append(", \"y\": ").append(num(p.getY()))
          .append(", \"elevation\": ").append(num(p.getElevation()))
          .append(", \"width\": ").append(num(p.getWidth()))
          .append(", \"depth\": ").append(num(p.getDepth()))
          .append(", \"height\": ").append(num(p.getHeight()))
          .append(", \"angle\": ").append(num(p.getAngle()))
          .append(", \"doorOrWindow\": ").append(p.isDoorOrWindow())
          .append(", \"light\": ").append(p instanceof HomeLight)
          .append(", \"visible\": ").append(p.isVisible())
          .append(", \"hasModel\": ").append(p.getModel() != null);
      if (extra != null && extra.get(p) != null) {
        sb.append(extra.get(p));
      }
      sb.append('}');
    }
    sb.append("]}");
    return sb.toString();
  }

  /** Pieces of groups are listed in place of the group (recursively). */
  static void flatten(List<HomePieceOfFurniture> furniture, List<HomePieceOfFurniture> out) {
    for (HomePieceOfFurniture p : furniture) {
      if (p instanceof HomeFurnitureGroup) {
        flatten(((HomeFurnitureGroup) p).getFurniture(), out);
      } else {
        out.add(p);
      }
    }
  }

  static String num(float f) {
    if (Float.isNaN(f) || Float.isInfinite(f)) {
      return "null";
    }
    return Float.toString(f); // shortest decimal that round-trips the float; valid JSON
  }

  /** str(s) with every non-ASCII char escaped too: error texts may quote binary junk. */
  static String asciiStr(String s) {
    String json = str(s);
    StringBuilder sb = new StringBuilder(json.length());
    for (int i = 0; i < json.length(); i++) {
      char c = json.charAt(i);
      if (c > 0x7e) {
        sb.append(String.format("\\u%04x", (int) c));
      } else {
        sb.append(c);
      }
    }
    return sb.toString();
  }

  static String str(String s) {
    if (s == null) {
      return "null";
    }
    StringBuilder sb = new StringBuilder("\"");
    for (int i = 0; i < s.length(); i++) {
      char c = s.charAt(i);
      switch (c) {
        case '"': sb.append("\\\""); break;
        case '\\': sb.append("\\\\"); break;
        case '\n': sb.append("\\n"); break;
        case '\r': sb.append("\\r"); break;
        case '\t': sb.append("\\t"); break;
        case '\b': sb.append("\\b"); break;
        case '\f': sb.append("\\f"); break;
        default:
          if (c < 0x20 || c == 0x2028 || c == 0x2029) {
            sb.append(String.format("\\u%04x", (int) c));
          } else {
            sb.append(c);
          }
      }
    }
    return sb.append('"').toString();
  }
}
